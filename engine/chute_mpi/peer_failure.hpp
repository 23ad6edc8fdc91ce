#pragma once
// Failures of one rank made failures of all. Most of a shared run's errors
// are found by every rank alike (they follow from reduced values: an
// overlap, a particle gone wild, bad input); some one rank may meet alone
// (an allocation, a cell grid that a particle far above the pile makes too
// tall). `together` runs such work and lets every rank know, before the
// next collective, whether any failed: the failing ranks rethrow their own
// error, the others throw PeerFailure. Nobody is left waiting.
#include <mpi.h>

#include <exception>
#include <stdexcept>

namespace chute::mpi {

class PeerFailure : public std::runtime_error {
 public:
  PeerFailure() : std::runtime_error("another rank could not go on (it says why)") {}
};

template <class F>
void together(MPI_Comm comm, F&& work) {
  std::exception_ptr failure;
  try {
    work();
  } catch (...) {
    failure = std::current_exception();
  }
  int failed = failure ? 1 : 0;
  MPI_Allreduce(MPI_IN_PLACE, &failed, 1, MPI_INT, MPI_MAX, comm);
  if (failure) std::rethrow_exception(failure);
  if (failed != 0) throw PeerFailure();
}

}  // namespace chute::mpi
