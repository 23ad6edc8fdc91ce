// The seed's standard chute, A = 20 x 10 with N = 2000 (h ~ 9 d): it flows at
// 24 deg, above theta_r(h) ~ 23 deg of the paper's flow rule, and stays at
// rest at 15 deg, below theta_1 = 19.6 deg.
#include <gtest/gtest.h>

#include <cmath>

#include "chute/pile_summary.hpp"
#include "chute/scene.hpp"

namespace chute {
namespace {

const Simulation& settled_standard_pile() {
  static const Simulation pile = [] {
    SceneSpec spec;
    spec.pile_count = 2000;
    spec.tilt_deg = 0.0;
    return build_scene(spec);
  }();
  return pile;
}

TEST(StandardChute, FlowsAt24Degrees) {
  Simulation sim = settled_standard_pile();
  sim.set_tilt_deg(24.0);
  std::vector<double> mean_vx;
  for (int tau = 0; tau < 4; ++tau) {
    sim.run(5000);  // 0.5 tau
    mean_vx.push_back(summarize(sim).mean_velocity_x);
  }
  for (std::size_t k = 1; k < mean_vx.size(); ++k) EXPECT_GT(mean_vx[k], mean_vx[k - 1]) << "at sample " << k;
  EXPECT_GT(mean_vx.back(), 0.1) << "a flowing pile moves a tenth of sqrt(g d) within 2 tau";
}

// Tilted gradually, at 15 deg per tau, as a pile is tilted in the paper: a
// sudden 15 deg step in the direction of gravity overshoots the static
// stresses by up to a factor two and makes the packing yield for a moment.
TEST(StandardChute, StaysAtRestAt15Degrees) {
  Simulation sim = settled_standard_pile();
  for (int k = 1; k <= 10000; ++k) {
    sim.set_tilt_deg(15.0 * k / 10000.0);
    sim.step();
  }
  sim.run(30000);
  const PileSummary s = summarize(sim);
  // A flowing pile at 24 deg has <v_x> ~ 0.1 and KE/N ~ 0.02 by now.
  EXPECT_LT(std::abs(s.mean_velocity_x), 2e-3);
  // As in the paper, a few surface particles may still tumble: one grain
  // rolling at 0.5 sqrt(g d) alone makes KE/N ~ 7e-5 here, so the whole
  // pile's kinetic energy is held to a twentieth of the flowing one, and the
  // bulk, below three quarters of the height, must be still.
  EXPECT_LT(s.kinetic_energy_per_particle, 1e-3);
  const Particles& p = sim.particles();
  double bulk_vx = 0.0;
  double bulk_kinetic_energy = 0.0;
  int bulk_count = 0;
  for (std::size_t i = p.fixed_count; i < p.size(); ++i) {
    if (p.position[i].z() - sim.base_surface() > 0.75 * s.height) continue;
    bulk_vx += p.velocity[i].x();
    bulk_kinetic_energy += 0.5 * p.mass[i] * p.velocity[i].squaredNorm();
    ++bulk_count;
  }
  EXPECT_LT(bulk_kinetic_energy / bulk_count, 5e-5);
  EXPECT_LT(std::abs(bulk_vx / bulk_count), 1e-3);
}

}  // namespace
}  // namespace chute
