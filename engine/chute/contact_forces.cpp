#include "chute/contact_forces.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <vector>

#include "chute/kernel_clones.hpp"
#include "chute/vec3.hpp"

namespace chute {

namespace {
// Folds one summary into another: a sum of counts and a maximum, the same
// in any order.
void merge(ContactSummary& into, const ContactSummary& part) {
  into.contact_count += part.contact_count;
  into.max_overlap_ratio = std::max(into.max_overlap_ratio, part.max_overlap_ratio);
  into.contact_part_pairs += part.contact_part_pairs;
  into.apart_part_scanned += part.apart_part_scanned;
  into.apart_part_evaluated += part.apart_part_evaluated;
  into.contact_part_busy += part.contact_part_busy;
  into.apart_part_busy += part.apart_part_busy;
}

// r_i - r_j by the minimum image, for positions wrapped into [0, L) and
// stored flat (x, y, z of particle i at 3 i), as PeriodicBox::wrapped_separation.
// The law and the pass that decides which pairs need it share it, so that
// both see the same separation.
[[gnu::always_inline]] inline void pair_separation(const double* position, std::size_t i3, std::size_t j3,
                                                   double length_x, double length_y, double r_ij[3]) {
  for (int a = 0; a < 3; ++a) r_ij[a] = position[i3 + a] - position[j3 + a];
  r_ij[0] = PeriodicBox::nearest_image(r_ij[0], length_x);
  r_ij[1] = PeriodicBox::nearest_image(r_ij[1], length_y);
}

// delta / min(d_i, d_j), as the contact loop and worst_overlap_pair both take it.
[[gnu::always_inline]] inline double overlap_ratio(double overlap, double d_i, double d_j) {
  return overlap / (d_i < d_j ? d_i : d_j);
}

// a x b for plain arrays, in the lane-wise loop below.
[[gnu::always_inline]] inline void cross(const double a[3], const double b[3], double out[3]) {
  out[0] = a[1] * b[2] - a[2] * b[1];
  out[1] = a[2] * b[0] - a[0] * b[2];
  out[2] = a[0] * b[1] - a[1] * b[0];
}

// Where the loop reads a pair's constants: its own row, or one of the two
// shared rows of a scene whose particles are all alike (no pair has two
// fixed particles, and fixed particles come first in storage).
struct PerPairConstants {
  const PairConstants* rows;
  // Field by field: a copy of the whole row stops the loop's vectorisation.
  [[gnu::always_inline]] PairConstants operator()(std::size_t k, std::uint32_t, std::uint32_t) const {
    const PairConstants& row = rows[k];
    return {row.diameter_first, row.diameter_second, row.effective_diameter, row.effective_mass};
  }
};
struct SharedConstants {
  PairConstants mobile;
  PairConstants with_fixed;
  std::uint32_t fixed_count;
  [[gnu::always_inline]] PairConstants operator()(std::size_t, std::uint32_t i, std::uint32_t j) const {
    const bool fixed = (i < fixed_count) | (j < fixed_count);
    return {fixed ? with_fixed.diameter_first : mobile.diameter_first,
            fixed ? with_fixed.diameter_second : mobile.diameter_second,
            fixed ? with_fixed.effective_diameter : mobile.effective_diameter,
            fixed ? with_fixed.effective_mass : mobile.effective_mass};
  }
};

// The law over `count` pairs, pair pair_index(m) for m in [0, count): one
// loop without branches that the compiler vectorises (the indirect loads
// become gathers). Its callers below are compiled for several instruction
// sets and one is picked at run time. The engine is built without
// floating-point contraction, each pair writes only its own slots, and the
// loop's only reductions, a count and a maximum, are exact in any order, so
// every instruction set and every split of the pairs among threads or
// vector lanes gives the same bits. Returns the pairs' summary.
template <class Law, class Constants, class PairIndex>
[[gnu::always_inline]] inline ContactSummary law_over_pairs(const Particles& particles,
                                                            const PeriodicBox& box, NeighbourList& list,
                                                            const Law& law, const Constants& constants_of,
                                                            double dt, std::size_t count,
                                                            PairIndex pair_index) {
  const std::uint32_t* first = list.first.data();
  const std::uint32_t* second = list.second.data();
  // The particles' vectors as flat arrays (x, y, z of particle i at 3 i):
  // plain indices are what the compiler can turn into gathers.
  static_assert(sizeof(Vec3) == 3 * sizeof(double));
  const double* position = particles.position.data()->data();
  const double* velocity = particles.velocity.data()->data();
  const double* angular_velocity = particles.angular_velocity.data()->data();
  Vec3* history = list.tangential_displacement.data();
  PairResult* result = list.result.data();
  std::size_t contact_count = 0;
  // The largest overlap ratio as the bits of a double: for doubles >= +0
  // their order is that of the bits as integers, and an integer maximum
  // vectorises where a floating-point one (NaN rules) does not.
  std::int64_t max_overlap_ratio_bits = 0;
  // Locals, not references: loads the compiler need not repeat per pair.
  const Law local_law = law;
  const Constants local_constants = constants_of;
  const double length_x = box.length_x;
  const double length_y = box.length_y;
#pragma GCC ivdep  // each pair writes only its own history and result
  for (std::size_t m = 0; m < count; ++m) {
    const std::size_t k = pair_index(m);
    const std::uint32_t i = first[k];
    const std::uint32_t j = second[k];
    const std::size_t i3 = 3 * std::size_t{i};
    const std::size_t j3 = 3 * std::size_t{j};
    double r_ij[3];
    pair_separation(position, i3, j3, length_x, length_y, r_ij);
    const PairConstants pair = local_constants(k, i, j);
    const double d_i = pair.diameter_first;
    const double d_j = pair.diameter_second;
    const double contact_distance = 0.5 * (d_i + d_j);
    const double distance = std::sqrt(r_ij[0] * r_ij[0] + r_ij[1] * r_ij[1] + r_ij[2] * r_ij[2]);
    const double inverse_distance = 1.0 / distance;
    ContactKinematics contact;
    for (int a = 0; a < 3; ++a) contact.normal[a] = r_ij[a] * inverse_distance;
    const bool touching = contact_distance - distance > 0.0;
    // Apart pairs go through the law with zero overlap (finite, discarded).
    contact.overlap = touching ? contact_distance - distance : 0.0;
    contact.effective_diameter = pair.effective_diameter;
    contact.effective_mass = pair.effective_mass;
    // Lever arms from the centres to the contact point, the middle of the
    // overlap: l_i + l_j = |r_ij|, the paper's eq. (6) (-1/2 r_ij x F_t for
    // equal spheres), which conserves angular momentum exactly.
    const double lever_i = 0.5 * (d_i - contact.overlap);
    const double lever_j = 0.5 * (d_j - contact.overlap);
    // Surface velocity of i relative to j at the contact point, which lies
    // at -l_i n from i and +l_j n from j: v_i - v_j - (l_i w_i + l_j w_j) x n.
    double spin[3], spin_cross_normal[3];
    for (int a = 0; a < 3; ++a)
      spin[a] = lever_i * angular_velocity[i3 + a] + lever_j * angular_velocity[j3 + a];
    cross(spin, contact.normal, spin_cross_normal);
    for (int a = 0; a < 3; ++a)
      contact.relative_velocity[a] = velocity[i3 + a] - velocity[j3 + a] - spin_cross_normal[a];
    double u[3] = {0.0, 0.0, 0.0};
    if constexpr (Law::has_history)
      for (int a = 0; a < 3; ++a) u[a] = history[k][a];
    const LawOutput out = local_law.evaluate(contact, u, dt);
    double normal_cross_tangential[3];
    cross(contact.normal, out.tangential, normal_cross_tangential);
    // A contact that ended forgets its history and leaves zeros.
    for (int a = 0; a < 3; ++a) {
      if constexpr (Law::has_history) history[k][a] = touching ? u[a] : 0.0;
      result[k].force_on_first[a] = touching ? out.force[a] : 0.0;
      result[k].normal_cross_tangential[a] = touching ? normal_cross_tangential[a] : 0.0;
    }
    result[k].overlap = contact.overlap;
    result[k].normal_force = out.normal_force;  // unselected: see PairResult
    contact_count += touching ? 1 : 0;
    max_overlap_ratio_bits = std::max(max_overlap_ratio_bits,
                                      std::bit_cast<std::int64_t>(overlap_ratio(contact.overlap, d_i, d_j)));
  }
  ContactSummary summary;
  summary.max_overlap_ratio = std::bit_cast<double>(max_overlap_ratio_bits);
  summary.contact_count = contact_count;
  return summary;
}

// The law over a range of pairs, and over listed pairs (distinct indices):
// one pair of clones per law and constants store.
template <class Law, class Constants>
CHUTE_KERNEL_CLONES ContactSummary evaluate_range(const Particles& particles, const PeriodicBox& box,
                                                  NeighbourList& list, const Law& law,
                                                  const Constants& constants, double dt, std::size_t begin,
                                                  std::size_t end) {
  return law_over_pairs(particles, box, list, law, constants, dt, end - begin,
                        [begin](std::size_t m) { return begin + m; });
}

template <class Law, class Constants>
CHUTE_KERNEL_CLONES ContactSummary evaluate_listed(const Particles& particles, const PeriodicBox& box,
                                                   NeighbourList& list, const Law& law,
                                                   const Constants& constants, double dt,
                                                   const std::uint32_t* listed, std::size_t count) {
  return law_over_pairs(particles, box, list, law, constants, dt, count,
                        [listed](std::size_t m) { return listed[m]; });
}

// Marks the pairs of [begin, end) that need the law: those that may touch
// (|r_ij|^2 below the square of the contact distance, with a margin far
// above the rounding of the law's own test, so that every pair the law
// would find touching is marked), and those that touched at their last
// evaluation (their results and histories are to be cleared). The others
// hold zeros, as the law would leave them.
template <class Constants>
CHUTE_KERNEL_CLONES void mark_pairs_to_evaluate(const Particles& particles, const PeriodicBox& box,
                                                const NeighbourList& list, const Constants& constants,
                                                std::size_t begin, std::size_t end, std::int64_t* marks) {
  const std::uint32_t* first = list.first.data();
  const std::uint32_t* second = list.second.data();
  const double* position = particles.position.data()->data();
  const PairResult* result = list.result.data();
  const double length_x = box.length_x;
  const double length_y = box.length_y;
  for (std::size_t k = begin; k < end; ++k) {
    double r_ij[3];
    pair_separation(position, 3 * std::size_t{first[k]}, 3 * std::size_t{second[k]}, length_x, length_y,
                    r_ij);
    const PairConstants pair = constants(k, first[k], second[k]);
    const double reach = (1.0 + 1e-9) * 0.5 * (pair.diameter_first + pair.diameter_second);
    const double distance2 = r_ij[0] * r_ij[0] + r_ij[1] * r_ij[1] + r_ij[2] * r_ij[2];
    marks[k - begin] = ((distance2 < reach * reach) | (result[k].overlap > 0.0)) ? 1 : 0;
  }
}

// Each pair writes only its own slots, so the pairs may be shared among
// threads in any way without changing a bit: each thread takes its part of
// the ranges of pairs (work_split.hpp).
//
// Each thread leaves its summary in a slot of its own, folded in thread
// order after the region: no lock. (A named critical section there crashed
// clang's OpenMP runtime under ThreadSanitizer when runs on threads of
// their own each opened a team: RELIABILITY.md.)
template <class Law, class Constants>
ContactSummary evaluate_all(const Particles& particles, const PeriodicBox& box, NeighbourList& list,
                            const Law& law, const Constants& constants, double dt, WorkSplit& split) {
  std::vector<ContactSummary> summaries(static_cast<std::size_t>(max_thread_count()));
  const std::size_t pairs = list.pair_count();
  const std::size_t apart_begin = list.contact_pairs_at_build();
  constexpr std::size_t kRange = 256;  // few enough that a range's marks fit on the stack
  const std::size_t contact_ranges = (apart_begin + kRange - 1) / kRange;
  const std::size_t apart_ranges = (pairs - apart_begin + kRange - 1) / kRange;
#pragma omp parallel if (static_cast <std::ptrdiff_t>(pairs) > kParallelMinimum)
  {
    const int t = thread_index();
    const double start = wall_seconds();
    ContactSummary summary;
    const WorkSplit::Part contact_part = split.part(contact_ranges, t, thread_count());
    for (std::size_t range = contact_part.begin; range < contact_part.end; ++range) {
      const std::size_t begin = range * kRange;
      const std::size_t end = std::min(apart_begin, begin + kRange);
      merge(summary, evaluate_range(particles, box, list, law, constants, dt, begin, end));
      summary.contact_part_pairs += end - begin;
    }
    const double contact_done = wall_seconds();
    // The pairs apart at the build: the law only for those that need it.
    const WorkSplit::Part apart_part = split.part(apart_ranges, t, thread_count());
    for (std::size_t range = apart_part.begin; range < apart_part.end; ++range) {
      const std::size_t begin = apart_begin + range * kRange;
      const std::size_t end = std::min(pairs, begin + kRange);
      std::int64_t marks[kRange];
      std::uint32_t listed[kRange];
      mark_pairs_to_evaluate(particles, box, list, constants, begin, end, marks);
      std::size_t count = 0;
      for (std::size_t k = begin; k < end; ++k)
        if (marks[k - begin] != 0) listed[count++] = static_cast<std::uint32_t>(k);
      merge(summary, evaluate_listed(particles, box, list, law, constants, dt, listed, count));
      summary.apart_part_scanned += end - begin;
      summary.apart_part_evaluated += count;
    }
    const double done = wall_seconds();
    summary.contact_part_busy = contact_done - start;
    summary.apart_part_busy = done - contact_done;
    split.add_busy(t, done - start);
    summaries[static_cast<std::size_t>(t)] = summary;
  }
  ContactSummary total;
  for (const ContactSummary& summary : summaries) merge(total, summary);
  return total;
}
}  // namespace

ContactSummary evaluate_pairs(const Particles& particles, const PeriodicBox& box, NeighbourList& list,
                              const ContactParameters& contact, double dt, WorkSplit* split) {
  if (list.keeps_history() != has_friction(contact))
    throw std::invalid_argument(list.keeps_history()
                                    ? "evaluate_pairs: a frictionless law with a list that keeps histories"
                                    : "evaluate_pairs: a frictional law with a list that keeps no history");
  WorkSplit equal;  // measures, but its parts stay equal: it is never rebalanced
  WorkSplit& parts = split != nullptr ? *split : equal;
  return with_law(contact, [&](const auto& law) {
    if (list.has_shared_constants()) {
      const SharedConstants shared{list.shared_constants(false), list.shared_constants(true),
                                   static_cast<std::uint32_t>(particles.fixed_count)};
      return evaluate_all(particles, box, list, law, shared, dt, parts);
    }
    return evaluate_all(particles, box, list, law, PerPairConstants{list.constants.data()}, dt, parts);
  });
}

std::size_t worst_overlap_pair(const NeighbourList& list, const Particles& particles) {
  std::size_t worst = 0;
  double largest = 0.0;
  for (std::size_t k = 0; k < list.pair_count(); ++k) {
    const PairConstants c = list.constants_of(k, particles);
    // As in the contact loop, so that the ratios compare equal to its maximum.
    const double ratio = overlap_ratio(list.result[k].overlap, c.diameter_first, c.diameter_second);
    if (ratio > largest) {
      largest = ratio;
      worst = k;
    }
  }
  return worst;
}

void gather_forces(Particles& particles, const NeighbourList& list) {
  const auto n = static_cast<std::ptrdiff_t>(particles.size());
#pragma omp parallel for schedule(static) if (n > kParallelMinimum)
  for (auto i = static_cast<std::ptrdiff_t>(particles.fixed_count); i < n; ++i)
    sum_contacts(particles, list, static_cast<std::size_t>(i));
}

}  // namespace chute
