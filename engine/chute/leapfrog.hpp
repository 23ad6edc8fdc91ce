#pragma once
// The velocity Verlet steps of one particle, shared by a run on one
// process (simulation.cpp) and a run shared among processes (chute_mpi),
// so that both take the very same arithmetic and round alike.
#include <cstddef>

#include "chute/box.hpp"
#include "chute/list_validity.hpp"
#include "chute/particles.hpp"

namespace chute {

// v += h (F / m + g), w += h T / I: half a kick when h is half the step.
inline void half_kick(Particles& p, std::size_t i, double half_dt, double inverse_mass,
                      double inverse_inertia, const Vec3& gravity) {
  p.velocity[i] += half_dt * (p.force[i] * inverse_mass + gravity);
  p.angular_velocity[i] += half_dt * (p.torque[i] * inverse_inertia);
}

// The first half kick and the drift of particle i, then its wrap into the
// box and its displacement noted for the list's validity (by thread t).
// False for a particle gone wild, which is left unwrapped (its image count
// would overflow) for the caller to report.
inline bool kick_and_drift(Particles& p, const PeriodicBox& box, ListValidity& validity, int t, std::size_t i,
                           double dt, double inverse_mass, double inverse_inertia, const Vec3& gravity) {
  half_kick(p, i, 0.5 * dt, inverse_mass, inverse_inertia, gravity);
  p.position[i] += dt * p.velocity[i];
  if (!within_reach(p, i)) return false;
  box.wrap(p.position[i], p.image_x[i], p.image_y[i]);
  validity.note(t, i, p.position[i], p.image_x[i], p.image_y[i]);
  return true;
}

}  // namespace chute
