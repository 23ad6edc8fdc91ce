#pragma once
// Internal to chute_engine_mpi: the collective moves of plain records
// (records.hpp) between the ranks of a communicator, as bytes.
#include <mpi.h>

#include <cstdint>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>
#include <vector>

namespace chute::mpi {

namespace detail {
inline std::vector<int> displacements(const std::vector<int>& counts) {
  std::vector<int> at(counts.size(), 0);
  std::partial_sum(counts.begin(), counts.end() - 1, at.begin() + 1);
  return at;
}
constexpr std::size_t kMaxBytes = static_cast<std::size_t>(std::numeric_limits<int>::max());
inline int byte_count(std::size_t records, std::size_t size) {
  const std::size_t bytes = records * size;
  // MPI counts are ints: one message must stay below 2 GiB.
  if (bytes > kMaxBytes)
    throw std::length_error("an exchange of " + std::to_string(bytes) + " bytes is beyond MPI's int counts");
  return static_cast<int>(bytes);
}
// Whether `counts` add up to less than 2 GiB (the displacements are ints too).
inline bool fits(const std::vector<int>& counts) {
  std::size_t total = 0;
  for (int c : counts) total += static_cast<std::size_t>(c);
  return total <= kMaxBytes;
}
// Every rank throws when any rank's exchange is too large: none is left waiting.
inline void require_fit(MPI_Comm comm, bool fit) {
  int too_large = fit ? 0 : 1;
  MPI_Allreduce(MPI_IN_PLACE, &too_large, 1, MPI_INT, MPI_MAX, comm);
  if (too_large != 0)
    throw std::length_error(
        "an exchange between the ranks is beyond MPI's int counts (2 GiB): use more ranks");
}
}  // namespace detail

// Sends outgoing[r] to rank r (every rank calls it); returns what arrived,
// by sending rank, each in its sender's order. Adds the bytes sent to
// other ranks to `bytes_sent`.
template <class T>
std::vector<T> exchange(MPI_Comm comm, const std::vector<std::vector<T>>& outgoing,
                        std::int64_t& bytes_sent) {
  int rank = 0, ranks = 1;
  MPI_Comm_rank(comm, &rank);
  MPI_Comm_size(comm, &ranks);
  std::vector<int> send_counts(static_cast<std::size_t>(ranks)), receive_counts(send_counts.size());
  std::vector<T> packed;
  std::size_t total_out = 0;
  for (const std::vector<T>& part : outgoing) total_out += part.size() * sizeof(T);
  detail::require_fit(comm, total_out <= detail::kMaxBytes);
  for (int r = 0; r < ranks; ++r) {
    const std::vector<T>& part = outgoing[static_cast<std::size_t>(r)];
    send_counts[static_cast<std::size_t>(r)] = detail::byte_count(part.size(), sizeof(T));
    packed.insert(packed.end(), part.begin(), part.end());
    if (r != rank) bytes_sent += send_counts[static_cast<std::size_t>(r)];
  }
  MPI_Alltoall(send_counts.data(), 1, MPI_INT, receive_counts.data(), 1, MPI_INT, comm);
  detail::require_fit(comm, detail::fits(receive_counts));
  const std::vector<int> send_at = detail::displacements(send_counts);
  const std::vector<int> receive_at = detail::displacements(receive_counts);
  const std::size_t total = static_cast<std::size_t>(receive_at.back()) + receive_counts.back();
  std::vector<T> arrived(total / sizeof(T));
  MPI_Alltoallv(packed.data(), send_counts.data(), send_at.data(), MPI_BYTE, arrived.data(),
                receive_counts.data(), receive_at.data(), MPI_BYTE, comm);
  return arrived;
}

// Every rank's `mine`, joined in rank order, on every rank (`root` < 0) or on rank `root` alone.
template <class T>
std::vector<T> gather(MPI_Comm comm, const std::vector<T>& mine, int root = -1) {
  int rank = 0, ranks = 1;
  MPI_Comm_rank(comm, &rank);
  MPI_Comm_size(comm, &ranks);
  detail::require_fit(comm, mine.size() * sizeof(T) <= detail::kMaxBytes);
  const int my_bytes = detail::byte_count(mine.size(), sizeof(T));
  // Every rank learns every count, so that all agree whether the whole fits.
  std::vector<int> counts(static_cast<std::size_t>(ranks));
  MPI_Allgather(&my_bytes, 1, MPI_INT, counts.data(), 1, MPI_INT, comm);
  detail::require_fit(comm, detail::fits(counts));
  const std::vector<int> at = detail::displacements(counts);
  const std::size_t total = static_cast<std::size_t>(at.back()) + counts.back();
  std::vector<T> all(root < 0 || rank == root ? total / sizeof(T) : 0);
  if (root < 0)
    MPI_Allgatherv(mine.data(), my_bytes, MPI_BYTE, all.data(), counts.data(), at.data(), MPI_BYTE, comm);
  else
    MPI_Gatherv(mine.data(), my_bytes, MPI_BYTE, all.data(), counts.data(), at.data(), MPI_BYTE, root, comm);
  return all;
}

}  // namespace chute::mpi
