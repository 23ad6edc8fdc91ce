// The flow-state criteria: synthetic traces for each state, then real runs
// that are at rest and accelerating (steady flow needs a long run: it is in
// test_steady_flow.cpp, labelled physics-long).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <optional>

#include "chute/errors.hpp"
#include "chute/flow_state.hpp"
#include "chute/pile_measures.hpp"
#include "chute/pile_summary.hpp"
#include "chute/scene.hpp"

namespace chute {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::vector<double> trace(int n, auto f) {
  std::vector<double> v;
  for (int k = 0; k < n; ++k) v.push_back(f(k));
  return v;
}

TEST(FlowStateCriteria, SyntheticTracesGetTheirStates) {
  // A deterministic "noise": a sum of incommensurate sines of unit amplitude.
  auto noise = [](int k) { return std::sin(1.7 * k) + 0.5 * std::sin(0.37 * k + 1.0); };
  EXPECT_EQ(classify_flow(trace(100, [&](int k) { return 1e-5 * (1.0 + 0.5 * noise(k)); })),
            FlowState::at_rest);
  EXPECT_EQ(classify_flow(trace(100, [&](int k) { return 0.2 * (1.0 + 0.03 * noise(k)); })),
            FlowState::steady);
  // A steady flow's slow wander within +-9 % of its mean, a window catching
  // its rise from -9 % to +9 %: still steady (apparent trend 18 %).
  EXPECT_EQ(
      classify_flow(trace(
          100,
          [&](int k) { return 0.2 * (1.0 + 0.09 * std::sin(kPi * (k / 99.0 - 0.5)) + 0.02 * noise(k)); })),
      FlowState::steady);
  EXPECT_EQ(
      classify_flow(trace(100, [&](int k) { return 0.2 * (1.0 + 0.005 * k) * (1.0 + 0.02 * noise(k)); })),
      FlowState::accelerating);
  EXPECT_EQ(classify_flow(trace(100, [&](int k) { return 0.2 * (1.0 - 0.004 * k); })),
            FlowState::decelerating);
  EXPECT_EQ(classify_flow(trace(100, [&](int k) { return 0.01 * (1.0 + 0.8 * noise(k)); })),
            FlowState::avalanching);
  EXPECT_EQ(classify_flow(trace(100, [&](int k) { return 0.2 * (1.0 + 0.2 * noise(k)); })),
            FlowState::irregular);
  EXPECT_THROW(classify_flow({1.0, 2.0}), InputError);
}

TEST(FlowStateCriteria, StatisticsMatchAHandCalculation) {
  // 1, 2, 3: mean 2, exact linear trend (change 2 over the window), no residual.
  const FlowStatistics s = flow_statistics({1.0, 2.0, 3.0});
  EXPECT_DOUBLE_EQ(s.mean, 2.0);
  EXPECT_DOUBLE_EQ(s.relative_trend, 1.0);
  EXPECT_NEAR(s.relative_fluctuation, 0.0, 1e-15);
}

// The last state a live window gave for `series`, fed sample by sample.
FlowState live_state(const std::vector<double>& series, std::size_t samples) {
  FlowStateWindow window(samples);
  std::optional<FlowState> last;
  for (double e : series)
    if (auto s = window.add(e, 1.0)) last = s;
  EXPECT_TRUE(last.has_value());
  return last.value_or(FlowState::irregular);
}

TEST(FlowStateWindow, ATrendTooSlowForTheShortWindowIsNotSteady) {
  // A pile approaching its steady flow: +2 % of the mean per short window of
  // 20 samples, with 1 % scatter. Each short window alone looks steady.
  auto noise = [](int k) { return std::sin(1.7 * k) + 0.5 * std::sin(0.37 * k + 1.0); };
  const auto rising = trace(400, [&](int k) { return 0.5 * (1.0 + 0.001 * k) * (1.0 + 0.01 * noise(k)); });
  const std::vector<double> last_window(rising.end() - 20, rising.end());
  EXPECT_EQ(classify_flow(last_window), FlowState::steady);
  EXPECT_EQ(live_state(rising, 20), FlowState::accelerating);
  // Falling as slowly: decelerating. Flat: steady, however long.
  const auto falling = trace(400, [&](int k) { return 0.5 * (1.0 - 0.001 * k) * (1.0 + 0.01 * noise(k)); });
  EXPECT_EQ(live_state(falling, 20), FlowState::decelerating);
  const auto flat = trace(800, [&](int k) { return 0.5 * (1.0 + 0.01 * noise(k)); });
  EXPECT_EQ(live_state(flat, 20), FlowState::steady);
  // A run's first windows: the long window judges from 3 means on only, so
  // the first two windows of the rise are steady, as the short window says.
  const std::vector<double> start(rising.begin(), rising.begin() + 40);
  EXPECT_EQ(live_state(start, 20), FlowState::steady);
}

TEST(FlowStateWindow, SpansAndRefusals) {
  FlowStateWindow window(4);
  for (int k = 0; k < 3; ++k) EXPECT_FALSE(window.add(1.0, 0.0).has_value()) << "sample " << k;
  EXPECT_EQ(window.add(1.0, 0.0), FlowState::steady);  // no still window: the kinetic energy alone
  EXPECT_EQ(window.trend_span(), 0u);                  // one mean: no long window yet
  for (int k = 0; k < 8; ++k) (void)window.add(1.0, 0.0);
  EXPECT_EQ(window.trend_span(), 3u);
  for (int k = 0; k < 100; ++k) (void)window.add(1.0, 0.0);
  EXPECT_EQ(window.trend_span(), FlowStateWindow::kTrendWindows);
  EXPECT_THROW(FlowStateWindow(2), InputError);
  EXPECT_THROW(FlowStateWindow(5, {}, FlowStateWindow::kTrendWindows, 2), InputError);
  FlowCriteria bad;
  bad.trend = -1.0;
  EXPECT_THROW(FlowStateWindow(5, bad), InputError);
  FlowCriteria no_still;
  no_still.still_speed = 0.0;
  EXPECT_THROW(FlowStateWindow(5, no_still), InputError);
  no_still = {};
  no_still.still_window = std::nan("");
  EXPECT_THROW(FlowStateWindow(5, no_still), InputError);
  EXPECT_THROW(is_still({0.0, 0.0}), InputError);
}

// An arrested pile that rings: kinetic energy 3 times the rest level, its mean
// v_x oscillating with an amplitude of 5e-3 and a period of 8 tau about zero
// (the long base after its cessation at 18 deg). Sampled every 0.02 tau; short
// windows of 1 tau, a still window of 20 tau.
TEST(FlowStateWindow, AnArrestedPileThatRingsIsAtRest) {
  const double dt = 0.02, period = 8.0, amplitude = 5e-3;
  const std::size_t short_window = 50, still = 1000;
  auto ringing = [&](int k) { return amplitude * std::sin(2.0 * std::numbers::pi * k * dt / period); };
  auto ke = [&](int k) { return 3e-4 * (1.0 + 0.05 * std::sin(1.7 * k)); };
  FlowStateWindow window(short_window, {}, FlowStateWindow::kTrendWindows, still);
  std::vector<FlowState> states;  // one per sample once the short window is full
  for (int k = 0; k < 3000; ++k)
    if (auto s = window.add(ke(k), ringing(k))) states.push_back(*s);
  ASSERT_EQ(states.size(), 3000u - short_window + 1);
  // Until the still window has filled, the kinetic energy alone: steady.
  const std::size_t full = still - short_window;  // the index of the first state with a full still window
  EXPECT_EQ(states[full - 1], FlowState::steady);
  // From then on the pile is still: its window mean of v_x is at most
  // amplitude period / (pi 20 tau) = 6.4e-4 < 1e-3.
  for (std::size_t k = full; k < states.size(); ++k)
    ASSERT_EQ(states[k], FlowState::at_rest) << "state " << k;
  // The same kinetic energy with a drift of 2e-3 on top: it flows (creep).
  FlowStateWindow creeping(short_window, {}, FlowStateWindow::kTrendWindows, still);
  std::optional<FlowState> last;
  for (int k = 0; k < 3000; ++k)
    if (auto s = creeping.add(ke(k), 2e-3 + ringing(k))) last = s;
  EXPECT_EQ(last, FlowState::steady);
  // ... and without the still window, the ringing pile is not at rest either.
  EXPECT_EQ(live_state(std::vector<double>(3000, 3e-4), short_window), FlowState::steady);
}

TEST(FlowState, StillnessIsTheWindowMeanOfTheMeanVelocity) {
  EXPECT_TRUE(is_still({5e-3, -5e-3, 1e-4}));        // mean 3.3e-5: the samples' size does not matter
  EXPECT_FALSE(is_still({1.1e-3, 1.1e-3, 1.0e-3}));  // moving 1.07e-3 per tau
  EXPECT_FALSE(is_still({-2e-3, -2e-3, -2e-3}));     // backwards counts as well
  FlowCriteria loose;
  loose.still_speed = 3e-3;
  EXPECT_TRUE(is_still({-2e-3, -2e-3, -2e-3}, loose));
}

std::vector<double> kinetic_trace(Simulation& sim, int samples, std::int64_t every) {
  std::vector<double> ke;
  for (int k = 0; k < samples; ++k) {
    sim.run(every);
    ke.push_back(summarize(sim).kinetic_energy_per_particle);
  }
  return ke;
}

TEST(FlowStateOfRuns, RestingPileIsAtRestAndSteepPileAccelerates) {
  SceneSpec spec;
  spec.length_x = 10.0;
  spec.length_y = 10.0;
  spec.pile_count = 1000;
  spec.tilt_deg = 0.0;
  const Simulation settled = build_scene(spec);

  Simulation rest = settled;
  rest.run(20000);
  EXPECT_EQ(classify_flow(kinetic_trace(rest, 20, 500)), FlowState::at_rest);

  Simulation steep = settled;
  steep.set_tilt_deg(35.0);  // far above theta_max: the pile accelerates
  steep.run(5000);
  EXPECT_EQ(classify_flow(kinetic_trace(steep, 20, 500)), FlowState::accelerating);
}

TEST(PileMeasures, HeightAndVelocitiesFromAProfileOfAKnownSlab) {
  // A synthetic frame: phi = 0.6 from 0 to 10 d, v_x = z (a linear profile).
  ProfileFrame f;
  for (int b = 0; b < 30; ++b) {
    const double z = -1.0 + 0.5 * (b + 0.5);
    f.z.push_back(z);
    f.volume_fraction.push_back(z > 0.0 && z < 10.0 ? 0.6 : 0.0);
    f.velocity_x.push_back(z > 0.0 && z < 10.0 ? z : 0.0);
  }
  const double area = 200.0, volume = 0.6 * 10.0 * area;
  const PileMeasures m = measure_pile(f, volume, area, 1.0);
  EXPECT_DOUBLE_EQ(m.bulk_volume_fraction, 0.6);
  EXPECT_NEAR(m.height, 10.0, 0.01);
  EXPECT_NEAR(m.height_from_count, 10.0, 1e-12);
  EXPECT_NEAR(m.surface_velocity, 9.0, 1e-12);  // the top 2 d: bins at 8.25 to 9.75, equal phi
  EXPECT_NEAR(m.depth_averaged_velocity, 5.0, 1e-12);
  EXPECT_NEAR(m.froude_number, 9.0 / std::sqrt(m.height), 1e-12);
}

}  // namespace
}  // namespace chute
