// Momentum balance of a flowing chute (physics-long): N = 2000 on A = 20 x 10
// at 24 deg, measured after 25 tau in two consecutive frames of 5 tau.
//
// Along x, a slab of the pile above height z is pushed by gravity and held
// by the shear stress across z:  -sigma_xz(z) = int_z^top rho phi (g sin theta - a_x) dz',
// with a_x the measured acceleration of the mean flow (0 in steady flow, where
// this is the paper's -sigma_xz / sigma_zz = tan theta). Along z:
// sigma_zz(z) = int_z^top rho phi g cos theta dz'. Both must hold in the bulk.
// At 25 tau the standard chute at 24 deg is still speeding up (it settles
// into steady flow after ~100 tau, docs/physics.md), so this first test
// measures the acceleration term instead of assuming it vanishes. The second
// runs into the steady state and checks the paper's own statements there:
// the flow state is steady and -sigma_xz / sigma_zz = tan theta in the bulk.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "chute/depth_profile.hpp"
#include "chute/flow_state.hpp"
#include "chute/pile_measures.hpp"
#include "chute/pile_summary.hpp"
#include "chute/scene.hpp"

namespace chute {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kTheta = 24.0 * kPi / 180.0;
constexpr double kDensity = 6.0 / kPi;  // m = 1 at d = 1
constexpr double kBinWidth = 0.5;

// The integral of a load per unit height from the top down to each bin's
// centre (half of the bin's own share): `load[k]` is its bin's integral.
std::vector<double> integral_from_top(const std::vector<double>& load) {
  std::vector<double> integral(load.size());
  double above = 0.0;
  for (std::size_t k = load.size(); k-- > 0;) {
    integral[k] = above + 0.5 * load[k];
    above += load[k];
  }
  return integral;
}

ProfileFrame next_frame(Simulation& sim, DepthProfiler& profiler) {
  while (!profiler.frame_ready()) {
    sim.step();
    if (profiler.due(sim.step_count())) profiler.sample(sim);
  }
  return profiler.take_frame();
}

// The standard chute (N = 2000 on 20 x 10) flowing at 24 deg for `steps`.
Simulation standard_chute_flowing_for(std::int64_t steps) {
  SceneSpec spec;
  spec.pile_count = 2000;
  spec.tilt_deg = 24.0;
  Simulation sim = build_scene(spec);
  sim.run(steps);
  return sim;
}

TEST(FlowingChute, ShearAndNormalStressCarryTheWeightAndTheAcceleration) {
  Simulation sim = standard_chute_flowing_for(250000);
  DepthProfiler profiler(ProfileSpec{kBinWidth, 0.0, 50000, 100}, sim);
  const ProfileFrame a = next_frame(sim, profiler);
  const ProfileFrame b = next_frame(sim, profiler);
  const double elapsed = 0.5 * (b.start_time + b.end_time) - 0.5 * (a.start_time + a.end_time);
  const PileMeasures m = measure_pile(b, 2000.0 * kPi / 6.0, sim.box().area(), 1.0);

  std::vector<double> shear_load(b.bins()), normal_load(b.bins());
  for (std::size_t k = 0; k < b.bins(); ++k) {
    const double phi = 0.5 * (a.volume_fraction[k] + b.volume_fraction[k]);
    const double accel = (b.velocity_x[k] - a.velocity_x[k]) / elapsed;
    shear_load[k] = kDensity * phi * (std::sin(kTheta) - accel) * kBinWidth;
    normal_load[k] = kDensity * phi * std::cos(kTheta) * kBinWidth;
  }
  const std::vector<double> shear = integral_from_top(shear_load);
  const std::vector<double> normal = integral_from_top(normal_load);
  int checked = 0;
  for (std::size_t k = 0; k < b.bins(); ++k) {
    if (b.z[k] < 2.0 || b.z[k] > m.height - 2.0) continue;
    const double sigma_xz = 0.5 * (a.stress(kXZ, k) + b.stress(kXZ, k));
    const double sigma_zz = 0.5 * (a.stress(kZZ, k) + b.stress(kZZ, k));
    std::printf(
        "[ balance ] z %5.2f  v_x %.3f  a_x %+.4f  -sxz %.4f (predicted %.4f)  szz %.4f (%.4f)  "
        "ratio %.4f (tan theta %.4f)\n",
        b.z[k], b.velocity_x[k], (b.velocity_x[k] - a.velocity_x[k]) / elapsed, -sigma_xz, shear[k], sigma_zz,
        normal[k], -sigma_xz / sigma_zz, std::tan(kTheta));
    EXPECT_NEAR(-sigma_xz, shear[k], 0.03 * shear[k]) << "z = " << b.z[k];
    EXPECT_NEAR(sigma_zz, normal[k], 0.03 * normal[k]) << "z = " << b.z[k];
    ++checked;
  }
  EXPECT_GT(checked, 5);
  EXPECT_GT(m.surface_velocity, 0.3) << "the pile must be flowing";
}

// Steady flow of the standard chute: after 120 tau at 24 deg, a 40 tau
// window of the kinetic energy is classified by the paper's criteria, and
// over the same window the bulk's stress ratio is tan theta and sigma_zz the
// weight above. About 3 minutes on two cores.
TEST(SteadyChute, FlowIsSteadyAndTheStressRatioIsTanTheta) {
  Simulation sim = standard_chute_flowing_for(1200000);
  // One frame of 40 tau, sampled every 100 steps; the kinetic energy every 0.5 tau.
  DepthProfiler profiler(ProfileSpec{kBinWidth, 0.0, 400000, 100}, sim);
  std::vector<double> kinetic_energy;
  while (!profiler.frame_ready()) {
    sim.step();
    if (profiler.due(sim.step_count())) profiler.sample(sim);
    if (sim.step_count() % 5000 == 0) kinetic_energy.push_back(summarize(sim).kinetic_energy_per_particle);
  }
  const ProfileFrame f = profiler.take_frame();
  const FlowStatistics stats = flow_statistics(kinetic_energy);
  std::printf("[ steady ] KE/N mean %.4f, fluctuation %.3f, trend %+.3f over %zu samples\n", stats.mean,
              stats.relative_fluctuation, stats.relative_trend, kinetic_energy.size());
  EXPECT_EQ(to_string(classify_flow(kinetic_energy)), to_string(FlowState::steady));

  const PileMeasures m = measure_pile(f, 2000.0 * kPi / 6.0, sim.box().area(), 1.0);
  std::printf("[ steady ] h %.2f, phi_bulk %.3f, surface v_x %.3f, mean v_x %.3f, Froude %.3f\n", m.height,
              m.bulk_volume_fraction, m.surface_velocity, m.depth_averaged_velocity, m.froude_number);
  std::vector<double> weight_load(f.bins());
  for (std::size_t k = 0; k < f.bins(); ++k)
    weight_load[k] = kDensity * f.volume_fraction[k] * std::cos(kTheta) * kBinWidth;
  const std::vector<double> weight = integral_from_top(weight_load);
  int checked = 0;
  for (std::size_t k = 0; k < f.bins(); ++k) {
    if (f.z[k] < 2.0 || f.z[k] > m.height - 2.0) continue;
    const double ratio = -f.stress(kXZ, k) / f.stress(kZZ, k);
    std::printf(
        "[ steady ] z %5.2f  phi %.3f  v_x %.3f  szz %.4f (weight %.4f)  -sxz/szz %.4f (tan theta %.4f)\n",
        f.z[k], f.volume_fraction[k], f.velocity_x[k], f.stress(kZZ, k), weight[k], ratio, std::tan(kTheta));
    EXPECT_NEAR(ratio, std::tan(kTheta), 0.03 * std::tan(kTheta)) << "z = " << f.z[k];
    EXPECT_NEAR(f.stress(kZZ, k), weight[k], 0.03 * weight[k]) << "z = " << f.z[k];
    ++checked;
  }
  EXPECT_GT(checked, 5);
}

}  // namespace
}  // namespace chute
