#pragma once
// A head-on collision of two free unit spheres through chute::Simulation,
// without gravity: the rebound over the impact speed, and the contact time
// from the first touch (known: free flight) to the last (extrapolated back
// from the rebound at constant speed), not rounded to steps. Shared by the
// suites that vary the law or the step; test_contact_law.cpp has the fuller
// one (oblique, fixed partners, unequal spheres) checked against an ODE.
#include "chute/simulation.hpp"

namespace chute::testing {

struct HeadOn {
  double restitution, duration;
};

// `parameters` as given, gravity off; the approach speed is v, with sphere
// 0 fixed when `against_fixed`. IntegrationError propagates.
inline HeadOn head_on_collision(EngineParameters parameters, double v, bool against_fixed = false) {
  parameters.gravity = 0.0;
  const double gap = 0.05;
  const double v_0 = against_fixed ? 0.0 : 0.5 * v;
  Particles q;
  q.add(Vec3(5.0, 5.0, 5.0), Vec3(v_0, 0, 0), Vec3::Zero(), 1.0, 1.0, against_fixed, 0);
  q.add(Vec3(6.0 + gap, 5.0, 5.0), Vec3(v_0 - v, 0, 0), Vec3::Zero(), 1.0, 1.0, false, 1);
  Simulation sim(q, PeriodicBox{20.0, 20.0}, parameters, 0.0);
  bool touched = false;
  while (sim.step_count() < 1'000'000) {
    sim.step();
    if (sim.last_contacts().contact_count > 0)
      touched = true;
    else if (touched)
      break;
  }
  const Particles& r = sim.particles();
  const std::size_t a = r.id[0] == 0 ? 0 : 1, b = 1 - a;
  const double rebound = r.velocity[b].x() - r.velocity[a].x();
  const double separation = r.position[b].x() - r.position[a].x();
  return {rebound / v, sim.time() - (separation - 1.0) / rebound - gap / v};
}

}  // namespace chute::testing
