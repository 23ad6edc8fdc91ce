#pragma once
// The contact laws of contact_law.hpp in Eigen vectors, for tests that set
// up one contact by hand: the engine's laws take plain doubles, which is
// what its vectorised loop needs.
#include "chute/contact_law.hpp"
#include "chute/vec3.hpp"

namespace chute::testing {

struct ContactGeometry {
  Vec3 normal;                // n = (r_i - r_j)/|r_i - r_j|
  double overlap;             // delta > 0
  double effective_diameter;  // d_eff
  double effective_mass;      // m_eff
  Vec3 relative_velocity;     // of i's surface relative to j's at the contact point
};

struct ContactForce {
  Vec3 force_on_i;        // F_n + F_t; j receives the opposite
  Vec3 tangential_force;  // F_t alone
  double normal_force;    // signed normal component (positive repulsive)
  double elastic_energy;
};

// One evaluation of `law`; `u` is the history, updated in place.
template <class Law>
ContactForce evaluate(const Law& law, const ContactGeometry& g, Vec3& u, double dt) {
  ContactKinematics c;
  for (int a = 0; a < 3; ++a) {
    c.normal[a] = g.normal[a];
    c.relative_velocity[a] = g.relative_velocity[a];
  }
  c.overlap = g.overlap;
  c.effective_diameter = g.effective_diameter;
  c.effective_mass = g.effective_mass;
  const LawOutput out = law.evaluate(c, u.data(), dt);
  return {Vec3(out.force[0], out.force[1], out.force[2]),
          Vec3(out.tangential[0], out.tangential[1], out.tangential[2]), out.normal_force,
          out.elastic_energy};
}

}  // namespace chute::testing
