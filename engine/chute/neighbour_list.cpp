#include "chute/neighbour_list.hpp"

#include <algorithm>
#include <functional>
#include <numeric>

namespace chute {

double NeighbourList::cutoff(const Particles& particles) const {
  double d_max = 0.0;
  for (double d : particles.diameter) d_max = std::max(d_max, d);
  return d_max + skin_;
}

void NeighbourList::find_pairs(const Particles& particles, const PeriodicBox& box, std::size_t begin,
                               std::size_t end, std::vector<std::uint32_t>& out_first,
                               std::vector<std::uint32_t>& out_second) const {
  // Each pair once: from i to the later particles of its own cell, and to
  // every particle of the forward half of the neighbouring cells.
  std::size_t cells[13];
  auto consider = [&](std::size_t i, std::size_t j, bool i_fixed, const Vec3& ri, double ri_half) {
    if (i_fixed && particles.is_fixed(j)) return;
    const double reach = ri_half + 0.5 * particles.diameter[j] + skin_;
    if (box.separation(ri, particles.position[j]).squaredNorm() >= reach * reach) return;
    const bool i_first = particles.id[i] < particles.id[j];
    out_first.push_back(static_cast<std::uint32_t>(i_first ? i : j));
    out_second.push_back(static_cast<std::uint32_t>(i_first ? j : i));
  };
  for (std::size_t i = begin; i < end; ++i) {
    const bool i_fixed = particles.is_fixed(i);
    const Vec3& ri = particles.position[i];
    const double ri_half = 0.5 * particles.diameter[i];
    const std::size_t own = grid_.cell_of(i);
    for (const std::uint32_t* p = grid_.begin(own); p != grid_.end(own); ++p)
      if (*p > i) consider(i, *p, i_fixed, ri, ri_half);
    const std::size_t count = grid_.forward_neighbour_cells(own, cells);
    for (std::size_t c = 0; c < count; ++c)
      for (const std::uint32_t* p = grid_.begin(cells[c]); p != grid_.end(cells[c]); ++p)
        consider(i, *p, i_fixed, ri, ri_half);
  }
}

void NeighbourList::build(const Particles& particles, const PeriodicBox& box,
                          const std::vector<ContactHistory>& contacts) {
  const double range = cutoff(particles);
  grid_.bin(particles, box, range);
  const std::size_t n = particles.size();
  // Each thread searches a contiguous block of particles; the blocks' pairs
  // joined in block order are the pairs of one search from 0 to n.
  const std::size_t blocks = n > static_cast<std::size_t>(kParallelMinimum) ? kBuildBlocks : 1;
  scratch_first_.resize(blocks);
  scratch_second_.resize(blocks);
#pragma omp parallel for schedule(static) if (blocks > 1)
  for (std::size_t b = 0; b < blocks; ++b) {
    scratch_first_[b].clear();
    scratch_second_[b].clear();
    find_pairs(particles, box, n * b / blocks, n * (b + 1) / blocks, scratch_first_[b], scratch_second_[b]);
  }
  first.clear();
  second.clear();
  for (std::size_t b = 0; b < blocks; ++b) {
    first.insert(first.end(), scratch_first_[b].begin(), scratch_first_[b].end());
    second.insert(second.end(), scratch_second_[b].begin(), scratch_second_[b].end());
  }
  const std::size_t pairs = first.size();
  tangential_displacement.assign(keeps_history_ ? pairs : 0, Vec3::Zero());
  result.assign(pairs, PairResult{Vec3::Zero(), Vec3::Zero(), 0.0, 0.0});
  if (keeps_history_) restore_histories(particles, contacts);
  put_contacts_first(particles, box);
  build_constants(particles);
  build_incidence(particles);
  ++builds_;
}

void NeighbourList::restore_histories(const Particles& particles,
                                      const std::vector<ContactHistory>& contacts) {
  if (contacts.empty()) return;
  // Rows of `contacts` by id_first (ids are dense in [0, n)).
  const std::size_t n = particles.size();
  scratch_row_start_.assign(n + 1, 0);
  for (const ContactHistory& c : contacts) ++scratch_row_start_[static_cast<std::size_t>(c.id_first) + 1];
  for (std::size_t i = 0; i < n; ++i) scratch_row_start_[i + 1] += scratch_row_start_[i];
  const auto pairs = static_cast<std::ptrdiff_t>(first.size());
#pragma omp parallel for schedule(static) if (pairs > kParallelMinimum)
  for (std::ptrdiff_t signed_k = 0; signed_k < pairs; ++signed_k) {
    const auto k = static_cast<std::size_t>(signed_k);
    const auto a = static_cast<std::size_t>(particles.id[first[k]]);
    const std::int32_t b = particles.id[second[k]];
    for (std::uint32_t e = scratch_row_start_[a]; e < scratch_row_start_[a + 1]; ++e) {
      if (contacts[e].id_second == b) {
        tangential_displacement[k] = contacts[e].tangential_displacement;
        break;
      }
    }
  }
}

void NeighbourList::put_contacts_first(const Particles& particles, const PeriodicBox& box) {
  const std::size_t pairs = first.size();
  auto is_contact = [&](std::size_t k) {
    const double reach = 0.5 * (particles.diameter[first[k]] + particles.diameter[second[k]]);
    return (keeps_history_ && tangential_displacement[k] != Vec3::Zero()) ||
           box.separation(particles.position[first[k]], particles.position[second[k]]).squaredNorm() <
               reach * reach;
  };
  std::vector<std::size_t> order(pairs);
  std::iota(order.begin(), order.end(), std::size_t{0});
  const auto apart = std::stable_partition(order.begin(), order.end(), is_contact);
  contact_pairs_at_build_ = static_cast<std::size_t>(apart - order.begin());
  auto reorder = [&](auto& values) {
    const auto copy = values;
    for (std::size_t k = 0; k < pairs; ++k) values[k] = copy[order[k]];
  };
  reorder(first);
  reorder(second);
  if (keeps_history_) reorder(tangential_displacement);
}

namespace {
// The constants of a pair (i, j); no pair has two fixed particles, so at
// most one mass is dropped.
PairConstants pair_constants(double d_i, double d_j, double m_i, double m_j, bool i_fixed, bool j_fixed) {
  const double mobile_mass_sum = (j_fixed ? 0.0 : m_i) + (i_fixed ? 0.0 : m_j);
  return {d_i, d_j, 2.0 * d_i * d_j / (d_i + d_j), m_i * m_j / mobile_mass_sum};
}
}  // namespace

void NeighbourList::build_constants(const Particles& particles) {
  const auto differs = [](const std::vector<double>& values) {
    return std::adjacent_find(values.begin(), values.end(), std::not_equal_to<>()) != values.end();
  };
  shared_constants_ = !differs(particles.diameter) && !differs(particles.mass);
  if (shared_constants_) {
    // Computed as the per-pair rows are, so that both stores give the same bits.
    const double d = particles.diameter.empty() ? 1.0 : particles.diameter[0];
    const double m = particles.mass.empty() ? 1.0 : particles.mass[0];
    shared_[0] = pair_constants(d, d, m, m, false, false);
    shared_[1] = pair_constants(d, d, m, m, false, true);
    constants.clear();
    return;
  }
  constants.resize(first.size());
  const auto pairs = static_cast<std::ptrdiff_t>(first.size());
#pragma omp parallel for schedule(static) if (pairs > kParallelMinimum)
  for (std::ptrdiff_t signed_k = 0; signed_k < pairs; ++signed_k) {
    const auto k = static_cast<std::size_t>(signed_k);
    const std::size_t i = first[k], j = second[k];
    const double d_i = particles.diameter[i], d_j = particles.diameter[j];
    constants[k] = pair_constants(d_i, d_j, particles.mass[i], particles.mass[j], particles.is_fixed(i),
                                  particles.is_fixed(j));
  }
}

void NeighbourList::build_incidence(const Particles& particles) {
  const std::size_t n = particles.size();
  const std::size_t pairs = first.size();
  incidence_start.assign(n + 1, 0);
  for (std::size_t k = 0; k < pairs; ++k) {
    ++incidence_start[first[k] + 1];
    ++incidence_start[second[k] + 1];
  }
  for (std::size_t i = 0; i < n; ++i) incidence_start[i + 1] += incidence_start[i];
  incidence.resize(2 * pairs);
  std::vector<std::uint32_t> fill(incidence_start.begin(), incidence_start.end() - 1);
  for (std::size_t k = 0; k < pairs; ++k) {
    incidence[fill[first[k]]++] = static_cast<std::int32_t>(k);
    incidence[fill[second[k]]++] = -static_cast<std::int32_t>(k) - 1;
  }
  // Sort each row by partner id: the order of every force sum then depends
  // on neither the storage order nor the moment of the build.
  auto partner_id = [&](std::int32_t e) {
    return e >= 0 ? particles.id[second[static_cast<std::size_t>(e)]]
                  : particles.id[first[static_cast<std::size_t>(-e - 1)]];
  };
  const auto signed_n = static_cast<std::ptrdiff_t>(n);
#pragma omp parallel for schedule(static) if (signed_n > kParallelMinimum)
  for (std::ptrdiff_t i = 0; i < signed_n; ++i) {
    std::sort(incidence.begin() + incidence_start[i], incidence.begin() + incidence_start[i + 1],
              [&](std::int32_t a, std::int32_t b) { return partner_id(a) < partner_id(b); });
  }
}

std::vector<ContactHistory> NeighbourList::contacts(const Particles& particles) const {
  std::vector<ContactHistory> out;
  if (!keeps_history_) return out;
  // By a counting sort on id_first (ids are dense in [0, n)), then each
  // short row by id_second: the order of a full sort, in linear time.
  const std::size_t n = particles.size();
  std::vector<std::uint32_t> row_start(n + 1, 0);
  std::size_t count = 0;
  for (std::size_t k = 0; k < first.size(); ++k)
    if (tangential_displacement[k] != Vec3::Zero()) {
      ++row_start[static_cast<std::size_t>(particles.id[first[k]]) + 1];
      ++count;
    }
  for (std::size_t i = 0; i < n; ++i) row_start[i + 1] += row_start[i];
  out.resize(count);
  std::vector<std::uint32_t> fill(row_start.begin(), row_start.end() - 1);
  for (std::size_t k = 0; k < first.size(); ++k) {
    if (tangential_displacement[k] == Vec3::Zero()) continue;
    const std::int32_t a = particles.id[first[k]];
    out[fill[static_cast<std::size_t>(a)]++] = {a, particles.id[second[k]], tangential_displacement[k]};
  }
  for (std::size_t i = 0; i < n; ++i)
    std::sort(out.begin() + row_start[i], out.begin() + row_start[i + 1],
              [](const ContactHistory& x, const ContactHistory& y) { return x.id_second < y.id_second; });
  return out;
}

std::size_t NeighbourList::memory_bytes() const {
  std::size_t block_bytes = 0;
  for (std::size_t b = 0; b < scratch_first_.size(); ++b)
    block_bytes += (scratch_first_[b].capacity() + scratch_second_[b].capacity()) * sizeof(std::uint32_t);
  return first.capacity() * sizeof(std::uint32_t) + second.capacity() * sizeof(std::uint32_t) +
         constants.capacity() * sizeof(PairConstants) + tangential_displacement.capacity() * sizeof(Vec3) +
         result.capacity() * sizeof(PairResult) + incidence_start.capacity() * sizeof(std::uint32_t) +
         incidence.capacity() * sizeof(std::int32_t) + scratch_row_start_.capacity() * sizeof(std::uint32_t) +
         block_bytes + grid_.memory_bytes();
}

}  // namespace chute
