#include "chute/contact_forces.hpp"

#include <algorithm>
#include <cmath>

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
}  // namespace

// Each pair writes only its own slots, so the pairs may be shared among
// threads in any way without changing a bit.
ContactSummary evaluate_pairs(const Particles& particles, const PeriodicBox& box, NeighbourList& list,
                              const HertzianContact& law, double dt) {
  ContactSummary total;
  const auto pairs = static_cast<std::ptrdiff_t>(list.pair_count());
#pragma omp parallel if (pairs > kParallelMinimum)
  {
    ContactSummary summary;
#pragma omp for schedule(static) nowait
    for (std::ptrdiff_t pair = 0; pair < pairs; ++pair) {
      const auto k = static_cast<std::size_t>(pair);
      const std::size_t i = list.first[k];
      const std::size_t j = list.second[k];
      const Vec3 r_ij = box.wrapped_separation(particles.position[i], particles.position[j]);
      const double d_i = particles.diameter[i];
      const double d_j = particles.diameter[j];
      const double contact_distance = 0.5 * (d_i + d_j);
      const double r2 = r_ij.squaredNorm();
      if (r2 >= contact_distance * contact_distance) {
        if (list.in_contact[k]) {  // the contact just ended: forget it
          list.in_contact[k] = 0;
          list.tangential_displacement[k].setZero();
          list.result[k] = PairResult{Vec3::Zero(), Vec3::Zero(), 0.0};
        }
        continue;
      }
      const double r = std::sqrt(r2);
      ContactGeometry g;
      g.normal = r_ij * (1.0 / r);
      g.overlap = contact_distance - r;
      // Lever arms from the centres to the contact point, the middle of the
      // overlap: l_i + l_j = |r_ij|, the paper's eq. (6) (-1/2 r_ij x F_t for
      // equal spheres), which conserves angular momentum exactly.
      const double lever_i = 0.5 * (d_i - g.overlap);
      const double lever_j = 0.5 * (d_j - g.overlap);
      g.effective_diameter = 2.0 * d_i * d_j / (d_i + d_j);
      const double m_i = particles.mass[i];
      const double m_j = particles.mass[j];
      g.effective_mass = particles.is_fixed(j) ? m_i : particles.is_fixed(i) ? m_j : m_i * m_j / (m_i + m_j);
      // Surface velocity of i relative to j at the contact point, which lies
      // at -l_i n from i and +l_j n from j.
      const Vec3 spin = lever_i * particles.angular_velocity[i] + lever_j * particles.angular_velocity[j];
      g.relative_velocity = particles.velocity[i] - particles.velocity[j] - spin.cross(g.normal);

      const ContactForce f = law.evaluate(g, list.tangential_displacement[k], dt);
      list.result[k] = PairResult{f.force_on_i, g.normal.cross(f.tangential_force), g.overlap};
      list.in_contact[k] = 1;
      ++summary.contact_count;
      // Compared by product: a division per contact costs more than the test.
      if (g.overlap > summary.max_overlap_ratio * std::min(d_i, d_j)) {
        summary.max_overlap_ratio = g.overlap / std::min(d_i, d_j);
        summary.worst_pair = k;
      }
    }
#pragma omp critical(chute_contact_summary)
    merge(total, summary);
  }
  return total;
}

void gather_forces(Particles& particles, const NeighbourList& list) {
  const auto n = static_cast<std::ptrdiff_t>(particles.size());
  const PairResult* result = list.result.data();
#pragma omp parallel for schedule(static) if (n > kParallelMinimum)
  for (auto signed_i = static_cast<std::ptrdiff_t>(particles.fixed_count); signed_i < n; ++signed_i) {
    const auto i = static_cast<std::size_t>(signed_i);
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
}

}  // namespace chute
