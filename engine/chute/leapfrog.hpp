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

// A particle's velocities after half a kick: v + h (F / m + g) and
// w + h T / I, with h half the step. The one place of the kick's
// arithmetic, so that both halves of a step round alike.
struct KickedVelocities {
  Vec3 velocity;
  Vec3 angular_velocity;
};
[[gnu::always_inline]] inline KickedVelocities kicked(const Particles& p, std::size_t i, double half_dt,
                                                      double inverse_mass, double inverse_inertia,
                                                      const Vec3& gravity) {
  return {p.velocity[i] + half_dt * (p.force[i] * inverse_mass + gravity),
          p.angular_velocity[i] + half_dt * (p.torque[i] * inverse_inertia)};
}

// Half a kick of particle i, in place. Inlined, so that a pass over the
// particles keeps them in registers.
[[gnu::always_inline]] inline void half_kick(Particles& p, std::size_t i, double half_dt, double inverse_mass,
                                             double inverse_inertia, const Vec3& gravity) {
  const KickedVelocities k = kicked(p, i, half_dt, inverse_mass, inverse_inertia, gravity);
  p.velocity[i] = k.velocity;
  p.angular_velocity[i] = k.angular_velocity;
}

// The first half kick and the drift of particle i, then its wrap into the
// box and its displacement noted for the list's validity (by thread t).
// False for a particle gone wild, which is left unwrapped (its image count
// would overflow) for the caller to report. The new velocities and position
// are taken in locals and stored once, without reading back what was just
// written.
[[gnu::always_inline]] inline bool kick_and_drift(Particles& p, const PeriodicBox& box,
                                                  ListValidity& validity, int t, std::size_t i, double dt,
                                                  double inverse_mass, double inverse_inertia,
                                                  const Vec3& gravity) {
  const auto [v, w] = kicked(p, i, 0.5 * dt, inverse_mass, inverse_inertia, gravity);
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
