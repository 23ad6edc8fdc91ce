#pragma once
// The terms of a chute's energies, one particle's or one pair's at a time:
// Simulation::energies sums them in id order on one process, and a run
// shared among processes (engine/chute_mpi) gathers them to sum them in the
// same order, so that both give the same bits.
#include <cstddef>

#include "chute/box.hpp"
#include "chute/neighbour_list.hpp"
#include "chute/particles.hpp"

namespace chute {

// Mobile particle i's translational and rotational kinetic energy and its
// gravitational energy (added as its negative: a - b and a + (-b) are the
// same bits), x unwrapped, under gravity g.
inline void particle_energy_terms(const Particles& p, const PeriodicBox& box, const Vec3& g, std::size_t i,
                                  double* out) {
  const double m = p.mass[i];
  out[0] = 0.5 * m * p.velocity[i].squaredNorm();
  out[1] = 0.5 * p.moment_of_inertia(i) * p.angular_velocity[i].squaredNorm();
  const Vec3& r = p.position[i];
  const double x_unwrapped = r.x() + p.image_x[i] * box.length_x;
  out[2] = -(m * (r.z() * g.z() + x_unwrapped * g.x()));
}

// The elastic energy of the list's pair k under `law` (contact_law.hpp's
// with_law): 0 for a pair apart.
template <class Law>
double pair_elastic_energy(const Law& law, const Particles& p, const PeriodicBox& box,
                           const NeighbourList& list, std::size_t k) {
  const std::size_t i = list.first[k], j = list.second[k];
  const PairConstants c = list.constants_of(k, p);
  const double delta =
      0.5 * (c.diameter_first + c.diameter_second) - box.separation(p.position[i], p.position[j]).norm();
  if (delta <= 0.0) return 0.0;
  const double* u = list.keeps_history() ? list.tangential_displacement[k].data() : nullptr;
  return law.elastic_energy(delta, c.effective_diameter, u);
}

}  // namespace chute
