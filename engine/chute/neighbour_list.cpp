#include "chute/neighbour_list.hpp"

#include <algorithm>
#include <cstdint>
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
  // every particle of the forward half of the neighbouring cells. The cells'
  // particles are read from copies in cell order (cell_x_ and the rest), so
  // a cell, and a row of cells in x, is one run of memory; each candidate
  // is tested without a branch and kept by advancing a count.
  const std::uint32_t* by_cell = grid_.particles_by_cell().data();
  const auto entry = [by_cell](const std::uint32_t* p) { return static_cast<std::size_t>(p - by_cell); };
  struct Run {
    std::size_t begin, end;
  };
  Run runs[13];
  std::size_t run_count = 0;
  std::size_t cells[13];
  std::size_t stencil_of = SIZE_MAX;
  std::vector<std::uint32_t> kept;
  const double length_x = box.length_x, length_y = box.length_y;
  const auto fixed_count = static_cast<std::uint32_t>(particles.fixed_count);
  for (std::size_t i = begin; i < end; ++i) {
    const std::size_t own = grid_.cell_of(i);
    // The mobile particles are stored in cell order, so the stencil's runs
    // are found once per cell, not once per particle.
    if (own != stencil_of) {
      const std::size_t count = grid_.forward_neighbour_cells(own, cells);
      run_count = 0;
      for (std::size_t c = 0; c < count; ++c) {
        const Run run{entry(grid_.begin(cells[c])), entry(grid_.end(cells[c]))};
        if (run_count > 0 && runs[run_count - 1].end == run.begin)
          runs[run_count - 1].end = run.end;
        else
          runs[run_count++] = run;
      }
      stencil_of = own;
    }
    const std::size_t own_end = entry(grid_.end(own));
    std::size_t candidates = own_end - (cell_slot_[i] + 1);
    for (std::size_t r = 0; r < run_count; ++r) candidates += runs[r].end - runs[r].begin;
    if (kept.size() < candidates) kept.resize(candidates);
    const bool i_fixed = particles.is_fixed(i);
    const double xi = cell_x_[cell_slot_[i]], yi = cell_y_[cell_slot_[i]], zi = cell_z_[cell_slot_[i]];
    const double ri_half = cell_half_[cell_slot_[i]];
    std::size_t count = 0;
    auto scan = [&](std::size_t run_begin, std::size_t run_end) {
      for (std::size_t e = run_begin; e < run_end; ++e) {
        const std::uint32_t j = by_cell[e];
        // Positions are wrapped into the box, so the minimum image is a
        // selection per axis (as in the contact loop).
        const double dx = PeriodicBox::nearest_image(xi - cell_x_[e], length_x);
        const double dy = PeriodicBox::nearest_image(yi - cell_y_[e], length_y);
        const double dz = zi - cell_z_[e];
        const double reach = ri_half + cell_half_[e] + skin_;
        const bool near = dx * dx + dy * dy + dz * dz < reach * reach;
        kept[count] = j;
        count += (near & !(i_fixed & (j < fixed_count))) ? 1 : 0;
      }
    };
    scan(cell_slot_[i] + 1, own_end);
    for (std::size_t r = 0; r < run_count; ++r) scan(runs[r].begin, runs[r].end);
    for (std::size_t c = 0; c < count; ++c) {
      const std::uint32_t j = kept[c];
      const bool i_first = particles.id[i] < particles.id[j];
      out_first.push_back(static_cast<std::uint32_t>(i_first ? i : j));
      out_second.push_back(static_cast<std::uint32_t>(i_first ? j : i));
    }
  }
}

void NeighbourList::build(const Particles& particles, const PeriodicBox& box,
                          const std::vector<ContactHistory>& contacts) {
  const double range = cutoff(particles);
  grid_.bin(particles, box, range);
  const std::size_t n = particles.size();
  copy_in_cell_order(particles);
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

void NeighbourList::copy_in_cell_order(const Particles& particles) {
  const std::vector<std::uint32_t>& by_cell = grid_.particles_by_cell();
  const std::size_t n = by_cell.size();
  cell_x_.resize(n);
  cell_y_.resize(n);
  cell_z_.resize(n);
  cell_half_.resize(n);
  cell_slot_.resize(n);
  for (std::size_t e = 0; e < n; ++e) {
    const std::uint32_t i = by_cell[e];
    cell_x_[e] = particles.position[i].x();
    cell_y_[e] = particles.position[i].y();
    cell_z_[e] = particles.position[i].z();
    cell_half_[e] = 0.5 * particles.diameter[i];
    cell_slot_[i] = static_cast<std::uint32_t>(e);
  }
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
    const Vec3 r = box.wrapped_separation(particles.position[first[k]], particles.position[second[k]]);
    return (keeps_history_ && tangential_displacement[k] != Vec3::Zero()) ||
           r.x() * r.x() + r.y() * r.y() + r.z() * r.z() < reach * reach;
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
  // Rows sorted by partner id, so that the order of every force sum depends
  // on neither the storage order nor the moment of the build, by two
  // counting passes instead of a sort per row: first each particle's row in
  // the pairs' order, then, visiting the particles in id order, each entry
  // handed to the partner's row, which so receives its partners in id order.
  unsorted_incidence_.resize(2 * pairs);
  std::vector<std::uint32_t> fill(incidence_start.begin(), incidence_start.end() - 1);
  for (std::size_t k = 0; k < pairs; ++k) {
    const auto entry = static_cast<std::int32_t>(k);
    unsorted_incidence_[fill[first[k]]++] = entry;
    unsorted_incidence_[fill[second[k]]++] = -entry - 1;
  }
  incidence.resize(2 * pairs);
  std::copy(incidence_start.begin(), incidence_start.end() - 1, fill.begin());
  for (const std::size_t j : particles.index_by_id()) {
    for (std::uint32_t e = incidence_start[j]; e < incidence_start[j + 1]; ++e) {
      // Pair k seen from j; the partner sees it with the other sign.
      const std::int32_t entry = unsorted_incidence_[e];
      const std::size_t k = static_cast<std::size_t>(entry >= 0 ? entry : -entry - 1);
      const std::uint32_t partner = entry >= 0 ? second[k] : first[k];
      incidence[fill[partner]++] = -entry - 1;
    }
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
         incidence.capacity() * sizeof(std::int32_t) + unsorted_incidence_.capacity() * sizeof(std::int32_t) +
         (cell_x_.capacity() + cell_y_.capacity() + cell_z_.capacity() + cell_half_.capacity()) *
             sizeof(double) +
         cell_slot_.capacity() * sizeof(std::uint32_t) +
         scratch_row_start_.capacity() * sizeof(std::uint32_t) + block_bytes + grid_.memory_bytes();
}

}  // namespace chute
