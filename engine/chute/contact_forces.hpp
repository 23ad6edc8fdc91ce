#pragma once
// The one contact loop: evaluates the contact law for every listed pair,
// then sums each particle's contact forces and torques in the order of its
// partners' ids. Two passes instead of one so that the sums are independent
// of storage order, of the list's build time and of the thread count.
#include <cstddef>

#include "chute/box.hpp"
#include "chute/contact_law.hpp"
#include "chute/neighbour_list.hpp"
#include "chute/particles.hpp"

namespace chute {

struct ContactSummary {
  double max_overlap_ratio = 0.0;  // largest delta / min(d_i, d_j)
  std::size_t worst_pair = 0;      // the pair where it occurs
  std::size_t contact_count = 0;
};

// Fills list.result and list.in_contact,
// and updates the histories.
ContactSummary evaluate_pairs(const Particles& particles, const PeriodicBox& box, NeighbourList& list,
                              const HertzianContact& law, double dt);

// Sets particles.force and particles.torque of mobile particles to the sum
// of their contacts (gravity is applied by the integrator).
void gather_forces(Particles& particles, const NeighbourList& list);

}  // namespace chute
