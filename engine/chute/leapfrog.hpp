#pragma once
// The velocity Verlet steps of one particle, shared by a run on one
// process (simulation.cpp) and a run shared among processes (chute_mpi),
// so that both take the very same arithmetic and round alike.
#include <cstddef>
#include <cstdint>

#include "chute/box.hpp"
#include "chute/list_validity.hpp"
#include "chute/particles.hpp"

namespace chute {

// v += h (F / m + g), w += h T / I: half a kick when h is half the step.
// Inlined, so that a pass over the particles keeps them in registers.
[[gnu::always_inline]] inline void half_kick(Particles& p, std::size_t i, double half_dt, double inverse_mass,
                                             double inverse_inertia, const Vec3& gravity) {
  p.velocity[i] += half_dt * (p.force[i] * inverse_mass + gravity);
  p.angular_velocity[i] += half_dt * (p.torque[i] * inverse_inertia);
}

// The first half kick and the drift of particle i, then its wrap into the
// box and its displacement noted for the list's validity (by thread t).
// False for a particle gone wild, which is left unwrapped (its image count
// would overflow) for the caller to report. The new velocities and position
// are taken in locals and stored once: the same arithmetic as half_kick and
// r += dt v, without reading back what was just written.
[[gnu::always_inline]] inline bool kick_and_drift(Particles& p, const PeriodicBox& box,
                                                  ListValidity& validity, int t, std::size_t i, double dt,
                                                  double inverse_mass, double inverse_inertia,
                                                  const Vec3& gravity) {
  const double half_dt = 0.5 * dt;
  const Vec3 v = p.velocity[i] + half_dt * (p.force[i] * inverse_mass + gravity);
  const Vec3 w = p.angular_velocity[i] + half_dt * (p.torque[i] * inverse_inertia);
  Vec3 r = p.position[i] + dt * v;
  p.velocity[i] = v;
  p.angular_velocity[i] = w;
  if (!within_reach(r, v, w)) {
    p.position[i] = r;
    return false;
  }
  std::int32_t image_x = p.image_x[i], image_y = p.image_y[i];
  box.wrap(r, image_x, image_y);
  p.position[i] = r;
  p.image_x[i] = image_x;
  p.image_y[i] = image_y;
  validity.note(t, i, r, image_x, image_y);
  return true;
}

}  // namespace chute
