// The long base's preparation ends at rest (issue: the long base from rest
// to rest). A pile as thick as the long base's (h ~ 50 d, on 20 x 10 d: the
// long base's height on a tenth of its length) is settled and then run
// under the real law at 0 deg. With contact damping alone it keeps a slow
// vertical "breathing" (docs/reproduction.md reports it on the long base,
// kinetic energy up to 3.2e-2 m g d per particle): the damping of this law
// vanishes with the overlaps, which are small near the top. A global drag
// while settling (SceneSpec::settle_drag) leaves it at rest.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

#include "chute/accuracy.hpp"
#include "chute/pile_summary.hpp"
#include "chute/scene.hpp"

namespace chute {
namespace {

constexpr double kRestLevel = 1e-4;  // the service's rest criterion, m g d per particle

SceneSpec thick_pile() {
  SceneSpec spec;
  spec.engine = with_accuracy(spec.engine, Accuracy::fast);
  spec.length_x = 20.0;
  spec.length_y = 10.0;
  spec.pile_count = 11459;  // h ~ 50 d, as the initiation preset's pile
  spec.tilt_deg = 0.0;
  spec.base = BaseKind::slab;
  return spec;
}

// The largest kinetic energy per particle over `tau` at 0 deg, looked at every 0.1 tau.
double largest_kinetic_energy(Simulation& sim, double tau) {
  const auto chunk = static_cast<std::int64_t>(0.1 / sim.parameters().time_step);
  double largest = 0.0;
  for (int c = 0; c < static_cast<int>(tau / 0.1); ++c) {
    sim.run(chunk);
    largest = std::max(largest, summarize(sim).kinetic_energy_per_particle);
  }
  return largest;
}

TEST(ThickPile, SettledUnderADragItStaysAtRestUnderTheRealLaw) {
  SceneSpec spec = thick_pile();
  spec.settle_drag = 1.0;
  spec.settle_time = 50.0;
  Simulation sim = build_scene(spec);
  const double largest = largest_kinetic_energy(sim, 5.0);
  std::printf("settle_drag 1: largest kinetic energy per particle over 5 tau at 0 deg: %.3g m g d\n",
              largest);
  EXPECT_LT(largest, kRestLevel);
}

TEST(ThickPile, SettledWithoutItKeepsBreathing) {
  Simulation sim = build_scene(thick_pile());
  const double largest = largest_kinetic_energy(sim, 5.0);
  std::printf("no drag: largest kinetic energy per particle over 5 tau at 0 deg: %.3g m g d\n", largest);
  EXPECT_GT(largest, 10.0 * kRestLevel);
}

}  // namespace
}  // namespace chute
