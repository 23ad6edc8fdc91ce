#include "chute/contact_forces.hpp"

#include <algorithm>
#include <cmath>

#include "chute/vec3.hpp"

namespace chute {

namespace {
// Folds one thread's summary into another. Ties in the overlap go to the
// lower pair index, so the result is the same for any thread count.
void merge(ContactSummary& into, const ContactSummary& part) {
  into.contact_count += part.contact_count;
  if (part.max_overlap_ratio > into.max_overlap_ratio ||
      (part.max_overlap_ratio == into.max_overlap_ratio && part.worst_pair < into.worst_pair)) {
    into.max_overlap_ratio = part.max_overlap_ratio;
    into.worst_pair = part.worst_pair;
  }
}

// a x b for plain arrays, in the lane-wise loop below.
[[gnu::always_inline]] inline void cross(const double a[3], const double b[3], double out[3]) {
  out[0] = a[1] * b[2] - a[2] * b[1];
  out[1] = a[2] * b[0] - a[0] * b[2];
  out[2] = a[0] * b[1] - a[1] * b[0];
}

// The law over a range of pairs, one loop without branches that the
// compiler vectorises (the indirect loads become gathers). It is compiled
// for several instruction sets and one is picked at run time. The engine is
// built without floating-point contraction, and the loop has no reductions,
// so every instruction set and every split of the pairs among threads or
// vector lanes gives the same bits.
[[gnu::target_clones("default", "avx2", "avx512f")]] void evaluate_range(
    const Particles& particles, const PeriodicBox& box, NeighbourList& list, const ContactParameters& p,
    double dt, std::size_t begin, std::size_t end) {
  const std::uint32_t* first = list.first.data();
  const std::uint32_t* second = list.second.data();
  // The particles' vectors as flat arrays (x, y, z of particle i at 3 i):
  // plain indices are what the compiler can turn into gathers.
  static_assert(sizeof(Vec3) == 3 * sizeof(double));
  const double* position = particles.position.data()->data();
  const double* velocity = particles.velocity.data()->data();
  const double* angular_velocity = particles.angular_velocity.data()->data();
  const PairConstants* constants = list.constants.data();
  Vec3* history = list.tangential_displacement.data();
  PairResult* result = list.result.data();
  // Locals, not references: loads the compiler need not repeat per pair.
  const ContactParameters law = p;
  const double length_x = box.length_x;
  const double length_y = box.length_y;
#pragma GCC ivdep  // each pair writes only its own history and result
  for (std::size_t k = begin; k < end; ++k) {
    const std::uint32_t i = first[k];
    const std::uint32_t j = second[k];
    const std::size_t i3 = 3 * std::size_t{i};
    const std::size_t j3 = 3 * std::size_t{j};
    // Minimum image for positions wrapped into [0, L), as PeriodicBox::wrapped_separation.
    double r_ij[3];
    for (int a = 0; a < 3; ++a) r_ij[a] = position[i3 + a] - position[j3 + a];
    r_ij[0] = PeriodicBox::nearest_image(r_ij[0], length_x);
    r_ij[1] = PeriodicBox::nearest_image(r_ij[1], length_y);
    const double d_i = constants[k].diameter_first;
    const double d_j = constants[k].diameter_second;
    const double contact_distance = 0.5 * (d_i + d_j);
    const double distance = std::sqrt(r_ij[0] * r_ij[0] + r_ij[1] * r_ij[1] + r_ij[2] * r_ij[2]);
    const double inverse_distance = 1.0 / distance;
    double normal[3];
    for (int a = 0; a < 3; ++a) normal[a] = r_ij[a] * inverse_distance;
    const bool touching = contact_distance - distance > 0.0;
    // Apart pairs go through the law with zero overlap (finite, discarded).
    const double overlap = touching ? contact_distance - distance : 0.0;
    // Lever arms from the centres to the contact point, the middle of the
    // overlap: l_i + l_j = |r_ij|, the paper's eq. (6) (-1/2 r_ij x F_t for
    // equal spheres), which conserves angular momentum exactly.
    const double lever_i = 0.5 * (d_i - overlap);
    const double lever_j = 0.5 * (d_j - overlap);
    const double effective_diameter = constants[k].effective_diameter;
    const double effective_mass = constants[k].effective_mass;
    // Surface velocity of i relative to j at the contact point, which lies
    // at -l_i n from i and +l_j n from j: v_i - v_j - (l_i w_i + l_j w_j) x n.
    double spin[3], spin_cross_normal[3], relative_velocity[3];
    for (int a = 0; a < 3; ++a)
      spin[a] = lever_i * angular_velocity[i3 + a] + lever_j * angular_velocity[j3 + a];
    cross(spin, normal, spin_cross_normal);
    for (int a = 0; a < 3; ++a)
      relative_velocity[a] = velocity[i3 + a] - velocity[j3 + a] - spin_cross_normal[a];
    double u[3] = {history[k][0], history[k][1], history[k][2]};
    const LawOutput out =
        hertz_law(law, dt, normal, overlap, effective_diameter, effective_mass, relative_velocity, u);
    double normal_cross_tangential[3];
    cross(normal, out.tangential, normal_cross_tangential);
    // A contact that ended forgets its history and leaves zeros.
    for (int a = 0; a < 3; ++a) {
      history[k][a] = touching ? u[a] : 0.0;
      result[k].force_on_first[a] = touching ? out.force[a] : 0.0;
      result[k].normal_cross_tangential[a] = touching ? normal_cross_tangential[a] : 0.0;
    }
    result[k].overlap = overlap;
    result[k].normal_force = touching ? out.normal_force : 0.0;
  }
}
}  // namespace

// Each pair writes only its own slots, so the pairs may be shared among
// threads in any way without changing a bit.
ContactSummary evaluate_pairs(const Particles& particles, const PeriodicBox& box, NeighbourList& list,
                              const HertzianContact& law, double dt) {
  ContactSummary total;
  const std::size_t pairs = list.pair_count();
  // Ranges of a few hundred pairs, so that the summary pass below reads
  // what the law has just written while it is still in cache.
  constexpr std::size_t kRange = 256;
  const double smallest_diameter =
      particles.diameter.empty() ? 0.0
                                 : *std::min_element(particles.diameter.begin(), particles.diameter.end());
  const auto ranges = static_cast<std::ptrdiff_t>((pairs + kRange - 1) / kRange);
#pragma omp parallel if (static_cast<std::ptrdiff_t>(pairs) > kParallelMinimum)
  {
    ContactSummary summary;
#pragma omp for schedule(static) nowait
    for (std::ptrdiff_t range = 0; range < ranges; ++range) {
      const std::size_t begin = static_cast<std::size_t>(range) * kRange;
      const std::size_t end = std::min(pairs, begin + kRange);
      evaluate_range(particles, box, list, law.p, dt, begin, end);
      for (std::size_t k = begin; k < end; ++k) {
        const double overlap = list.result[k].overlap;
        const bool touching = overlap > 0.0;
        list.in_contact[k] = touching ? 1 : 0;
        summary.contact_count += touching ? 1 : 0;
        // A cheap filter first (no pair's d_min is below the smallest
        // diameter), so that the pair's diameters are read only for the few
        // pairs that may raise the running maximum.
        if (overlap > summary.max_overlap_ratio * smallest_diameter) {
          const double d_min = std::min(list.constants[k].diameter_first, list.constants[k].diameter_second);
          if (overlap > summary.max_overlap_ratio * d_min) {
            summary.max_overlap_ratio = overlap / d_min;
            summary.worst_pair = k;
          }
        }
      }
    }
#pragma omp critical(chute_contact_summary)
    merge(total, summary);
  }
  return total;
}

void gather_forces(Particles& particles, const NeighbourList& list) {
  const auto n = static_cast<std::ptrdiff_t>(particles.size());
#pragma omp parallel for schedule(static) if (n > kParallelMinimum)
  for (auto i = static_cast<std::ptrdiff_t>(particles.fixed_count); i < n; ++i)
    sum_contacts(particles, list, static_cast<std::size_t>(i));
}

}  // namespace chute
