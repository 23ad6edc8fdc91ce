// Restoring a saved state continues the trajectory bit for bit: at several
// steps, including the step right after a tilt change and steps between
// neighbour-list rebuilds.
#include <gtest/gtest.h>

#include "chute/errors.hpp"
#include "chute/scene.hpp"
#include "test_util.hpp"

namespace chute {
namespace {

using testing::expect_same_by_id;

TEST(Restart, RestoredStateContinuesBitForBit) {
  SceneSpec spec;
  spec.length_x = 10.0;
  spec.length_y = 6.0;
  spec.pile_count = 800;
  spec.tilt_deg = 30.0;
  spec.polydispersity = 0.05;
  Simulation reference = build_scene(spec);
  reference.run(8000);  // flowing: the list is rebuilt every few hundred steps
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
  }
}

TEST(Restart, RefusesAnInconsistentState) {
  SceneSpec spec;
  spec.length_x = 6.0;
  spec.length_y = 6.0;
  spec.pile_count = 100;
  spec.base = BaseKind::monolayer;
  const Simulation sim = build_scene(spec);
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
