#pragma once
// Sums over the mobile particles, and over the pairs, in the order of the
// ids: the order that gives the same bits whatever the storage order, the
// moment of the list's build and the thread count. Each term is computed in
// parallel into the slot of its id (or of its pair) and only the additions
// run in id order, on one thread, over slots that lie in a row. The
// measurements (energies, the trace) took a tenth to a fifth of a long
// campaign's run thread when one thread did both, jumping through memory
// by id.
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "chute/neighbour_list.hpp"
#include "chute/particles.hpp"

namespace chute {

// Sums of K terms over the mobile particles in id order: `terms(i, out)`
// writes particle i's K terms (storage index i) to out[0..K). Each sum
// starts at +0.0 and adds the terms one id after another, as a loop over
// index_by_id() that skips the fixed particles would: their slots hold
// +0.0, which changes no bit of such a sum (see sum_pairs_by_ids).
template <std::size_t K, class Terms>
std::array<double, K> sum_mobile_by_id(const Particles& particles, Terms terms) {
  // Per calling thread, kept between calls: a measurement every few steps
  // should not allocate and fault in megabytes each time. (K doubles per
  // particle that Simulation::memory_bytes does not count, held until the
  // thread ends.)
  thread_local std::vector<double> slots;
  const std::size_t n = particles.size();
  slots.resize(K * n);
  const auto end = static_cast<std::ptrdiff_t>(n);
  double* slot = slots.data();
#pragma omp parallel for schedule(static) if (end > kParallelMinimum)
  for (std::ptrdiff_t i = 0; i < end; ++i) {
    const auto index = static_cast<std::size_t>(i);
    double* out = slot + K * static_cast<std::size_t>(particles.id[index]);
    if (particles.is_fixed(index))
      for (std::size_t c = 0; c < K; ++c) out[c] = 0.0;
    else
      terms(index, out);
  }
  std::array<double, K> sum{};
  for (std::size_t id = 0; id < n; ++id)
    for (std::size_t c = 0; c < K; ++c) sum[c] += slot[K * id + c];
  return sum;
}

// The sum over the list's pairs in the order of (id_first, id_second) of
// term(k), pair k's value. A pair that adds nothing gives +0.0, which leaves
// the sum's bits as if it had been left out: x + 0.0 == x for every x but
// -0.0, and a sum that starts at +0.0 never is -0.0.
template <class Term>
double sum_pairs_by_ids(const NeighbourList& list, const std::vector<std::size_t>& index_by_id, Term term) {
  thread_local std::vector<double> values;
  const std::size_t pairs = list.pair_count();
  values.resize(pairs);
  double* value = values.data();
  const auto end = static_cast<std::ptrdiff_t>(pairs);
#pragma omp parallel for schedule(static) if (end > kParallelMinimum)
  for (std::ptrdiff_t k = 0; k < end; ++k) value[k] = term(static_cast<std::size_t>(k));
  double sum = 0.0;
  list.for_each_pair_by_ids(index_by_id, [&](std::size_t k) { sum += value[k]; });
  return sum;
}

}  // namespace chute
