// Momentum balance of a flowing chute (physics-long): N = 2000 on A = 20 x 10
// at 24 deg, measured after 25 tau in two consecutive frames of 5 tau.
//
// Along x, a slab of the pile above height z is pushed by gravity and held
// by the shear stress across z:  -sigma_xz(z) = int_z^top rho phi (g sin theta - a_x) dz',
// with a_x the measured acceleration of the mean flow (0 in steady flow, where
// this is the paper's -sigma_xz / sigma_zz = tan theta). Along z:
// sigma_zz(z) = int_z^top rho phi g cos theta dz'. Both must hold in the bulk.
// In this model the standard chute at 24 deg is still speeding up slowly
// after 25 tau (docs/physics.md), so the acceleration term is measured, not
// assumed to vanish; the test also reports how far the stress ratio is from
// tan theta.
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

ProfileFrame next_frame(Simulation& sim, DepthProfiler& profiler) {
  while (!profiler.frame_ready()) {
    sim.step();
    if (profiler.due(sim.step_count())) profiler.sample(sim);
  }
  return profiler.take_frame();
}

TEST(FlowingChute, ShearAndNormalStressCarryTheWeightAndTheAcceleration) {
  SceneSpec spec;
  spec.pile_count = 2000;
  spec.tilt_deg = 24.0;
  Simulation sim = build_scene(spec);
  sim.run(250000);
  DepthProfiler profiler(ProfileSpec{0.5, 0.0, 50000, 100}, sim);
  const ProfileFrame a = next_frame(sim, profiler);
  const ProfileFrame b = next_frame(sim, profiler);
  const double elapsed = 0.5 * (b.start_time + b.end_time) - 0.5 * (a.start_time + a.end_time);
  const double theta = 24.0 * kPi / 180.0;
  const double density = 6.0 / kPi;  // m = 1 at d = 1
  const double w = 0.5;
  const PileMeasures m = measure_pile(b, 2000.0 * kPi / 6.0, sim.box().area(), 1.0);

  // Integrals from the top down to each bin's centre (half of its own bin).
  std::vector<double> shear(b.bins()), normal(b.bins());
  double shear_above = 0.0, normal_above = 0.0;
  for (std::size_t k = b.bins(); k-- > 0;) {
    const double phi = 0.5 * (a.volume_fraction[k] + b.volume_fraction[k]);
    const double accel = (b.velocity_x[k] - a.velocity_x[k]) / elapsed;
    const double shear_load = density * phi * (std::sin(theta) - accel) * w;
    const double normal_load = density * phi * std::cos(theta) * w;
    shear[k] = shear_above + 0.5 * shear_load;
    normal[k] = normal_above + 0.5 * normal_load;
    shear_above += shear_load;
    normal_above += normal_load;
  }
  int checked = 0;
  for (std::size_t k = 0; k < b.bins(); ++k) {
    if (b.z[k] < 2.0 || b.z[k] > m.height - 2.0) continue;
    const double sigma_xz = 0.5 * (a.stress(kXZ, k) + b.stress(kXZ, k));
    const double sigma_zz = 0.5 * (a.stress(kZZ, k) + b.stress(kZZ, k));
    std::printf(
        "[ balance ] z %5.2f  v_x %.3f  a_x %+.4f  -sxz %.4f (predicted %.4f)  szz %.4f (%.4f)  "
        "ratio %.4f (tan theta %.4f)\n",
        b.z[k], b.velocity_x[k], (b.velocity_x[k] - a.velocity_x[k]) / elapsed, -sigma_xz, shear[k], sigma_zz,
        normal[k], -sigma_xz / sigma_zz, std::tan(theta));
    EXPECT_NEAR(-sigma_xz, shear[k], 0.03 * shear[k]) << "z = " << b.z[k];
    EXPECT_NEAR(sigma_zz, normal[k], 0.03 * normal[k]) << "z = " << b.z[k];
    ++checked;
  }
  EXPECT_GT(checked, 5);
  EXPECT_GT(m.surface_velocity, 0.3) << "the pile must be flowing";
}

}  // namespace
}  // namespace chute
