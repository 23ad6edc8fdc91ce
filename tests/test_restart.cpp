// Restoring a saved state continues the trajectory bit for bit: at several
// steps, including the step right after a tilt change and steps between
// neighbour-list rebuilds.
#include <gtest/gtest.h>

#include "chute/depth_profile.hpp"
#include "chute/errors.hpp"
#include "chute/pile_summary.hpp"
#include "chute/scene.hpp"
#include "small_pile.hpp"
#include "test_util.hpp"

namespace chute {
namespace {

using testing::expect_same_by_id;
using testing::same_bits;

// One profile sample of the current state, taken as a frame.
ProfileFrame profile_now(const Simulation& sim) {
  DepthProfiler profiler(ProfileSpec{0.5, 0.0, 1, 1}, sim);
  profiler.sample(sim);
  return profiler.take_frame();
}

TEST(Restart, RestoredStateContinuesBitForBit) {
  SceneSpec spec;
  spec.length_x = 10.0;
  spec.length_y = 6.0;
  spec.pile_count = 800;
  spec.tilt_deg = 30.0;
  spec.polydispersity = 0.05;
  // A thin skin, so that the young flow rebuilds its list every few hundred
  // steps and the restored runs cross rebuilds at other steps than the reference.
  spec.engine.skin = 0.01;
  Simulation reference = build_scene(spec);
  reference.run(8000);  // flowing
  const std::size_t builds_before = reference.neighbour_list().build_count();
  const std::int64_t end = 12000;
  const std::int64_t tilt_change = 9500;
  std::vector<Simulation> restored;
  for (std::int64_t s = 8000; s < end; ++s) {
    if (s == tilt_change) reference.set_tilt_deg(20.0);
    if (s == 8700 || s == tilt_change || s == 10333)
      restored.push_back(Simulation::restore(reference.state()));
    reference.step();
  }
  ASSERT_GT(reference.neighbour_list().build_count(), builds_before + 3);
  ASSERT_EQ(restored.size(), 3u);
  for (Simulation& sim : restored) {
    const std::int64_t from = sim.step_count();
    while (sim.step_count() < end) {  // replaying the tilt command at its step
      if (sim.step_count() == tilt_change) sim.set_tilt_deg(20.0);
      sim.step();
    }
    EXPECT_EQ(sim.tilt_deg(), 20.0);
    SCOPED_TRACE("restored at step " + std::to_string(from));
    expect_same_by_id(reference.particles(), sim.particles());
    // The measurements too: their sums run in the order of the ids, not in
    // the storage order, which the restored run's sort chose afresh.
    const Energies a = reference.energies(), b = sim.energies();
    EXPECT_TRUE(same_bits(a.kinetic_translational, b.kinetic_translational));
    EXPECT_TRUE(same_bits(a.kinetic_rotational, b.kinetic_rotational));
    EXPECT_TRUE(same_bits(a.gravitational, b.gravitational));
    EXPECT_TRUE(same_bits(a.elastic, b.elastic));
    const PileSummary pa = summarize(reference), pb = summarize(sim);
    EXPECT_TRUE(same_bits(pa.mean_velocity_x, pb.mean_velocity_x));
    EXPECT_TRUE(same_bits(pa.height, pb.height));
    const ProfileFrame fa = profile_now(reference), fb = profile_now(sim);
    EXPECT_TRUE(same_bits(fa.volume_fraction, fb.volume_fraction));
    EXPECT_TRUE(same_bits(fa.velocity_x, fb.velocity_x));
    EXPECT_TRUE(same_bits(fa.temperature, fb.temperature));
    for (int c = 0; c < kStressComponents; ++c) {
      EXPECT_TRUE(same_bits(fa.stress_kinetic[c], fb.stress_kinetic[c])) << "component " << c;
      EXPECT_TRUE(same_bits(fa.stress_contact[c], fb.stress_contact[c])) << "component " << c;
    }
  }
}

TEST(Restart, RefusesAnInconsistentState) {
  const Simulation sim = build_scene(testing::small_pile(100, 6.0, 6.0));
  SimulationState bad = sim.state();
  bad.particles.force.pop_back();
  EXPECT_THROW(Simulation::restore(bad), InputError);
  bad = sim.state();
  bad.step = -1;
  EXPECT_THROW(Simulation::restore(bad), InputError);
  bad = sim.state();
  bad.tilt_deg = 90.0;
  EXPECT_THROW(Simulation::restore(bad), InputError);
  ASSERT_GE(sim.state().contacts.size(), 2u);
  bad = sim.state();
  bad.contacts[0].id_second = 100000;  // no such particle
  EXPECT_THROW(Simulation::restore(bad), InputError);
  bad = sim.state();
  std::swap(bad.contacts[0], bad.contacts[1]);  // out of order
  EXPECT_THROW(Simulation::restore(bad), InputError);
  bad = sim.state();
  std::swap(bad.contacts[0].id_first, bad.contacts[0].id_second);  // reversed pair
  EXPECT_THROW(Simulation::restore(bad), InputError);
}

}  // namespace
}  // namespace chute
