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
#include "chute/work_split.hpp"

namespace chute {

struct ContactSummary {
  double max_overlap_ratio = 0.0;  // largest delta / min(d_i, d_j)
  std::size_t contact_count = 0;
  // What the loop did, for the step account (step_account.hpp): the pairs
  // that touched at the list's build go through the law; the others are
  // distance-tested and go through the law only when they may touch.
  std::size_t contact_part_pairs = 0;
  std::size_t apart_part_scanned = 0;
  std::size_t apart_part_evaluated = 0;
  double contact_part_busy = 0.0;  // thread-seconds
  double apart_part_busy = 0.0;
};

// Fills list.result and updates the histories, with the law that `contact`
// selects (contact_law.hpp's with_law). The list must keep histories
// exactly when the contact has friction (std::invalid_argument otherwise).
// With a `split`, the threads take its parts of the pairs and report their
// busy time to it; without, equal parts. Neither changes a bit.
ContactSummary evaluate_pairs(const Particles& particles, const PeriodicBox& box, NeighbourList& list,
                              const ContactParameters& contact, double dt, WorkSplit* split = nullptr);

// The pair with the largest overlap ratio after evaluate_pairs (the first
// of equals), for error reports: one more pass over the pairs.
std::size_t worst_overlap_pair(const NeighbourList& list, const Particles& particles);

// Sets particles.force[i] and particles.torque[i] to the sum of particle
// i's contacts, in the order of its partners' ids (gravity is applied by
// the integrator). Inline, so that the integrator can kick each particle as
// soon as its sum is known, in the same pass.
[[gnu::always_inline]] inline void sum_contacts(Particles& particles, const NeighbourList& list,
                                                std::size_t i) {
  const PairResult* result = list.result.data();
  Vec3 force = Vec3::Zero();
  // torque = sum over contacts of -(R_i - delta/2) n x F_t
  Vec3 radius_moment = Vec3::Zero();   // sum of n x F_t
  Vec3 overlap_moment = Vec3::Zero();  // sum of delta n x F_t
  for (std::uint32_t e = list.incidence_start[i]; e < list.incidence_start[i + 1]; ++e) {
    const std::int32_t entry = list.incidence[e];
    const bool is_first = entry >= 0;
    const PairResult& r = result[is_first ? entry : -entry - 1];
    // Multiplying by -1 is exact, so this is x - f bit for bit, without a branch.
    force += (is_first ? 1.0 : -1.0) * r.force_on_first;
    radius_moment += r.normal_cross_tangential;
    overlap_moment += r.overlap * r.normal_cross_tangential;
  }
  particles.force[i] = force;
  particles.torque[i] = 0.5 * (overlap_moment - particles.diameter[i] * radius_moment);
}

// sum_contacts for every mobile particle.
void gather_forces(Particles& particles, const NeighbourList& list);

}  // namespace chute
