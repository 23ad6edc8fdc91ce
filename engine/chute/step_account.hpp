#pragma once
// Where the steps' time goes: the engine's own timers around each pass of a
// step, read by the thread that runs the step (wall) and by each thread
// around its own part (busy, summed over the threads), so that
// wall * threads - busy is the time threads waited at the pass's end for
// the slowest one. Counts beside the times say what the passes did. The
// timers cost a few clock reads per pass and step, nothing per particle.
#include <array>
#include <cstdint>

namespace chute {

struct StepAccount {
  enum Pass : int {
    kick_drift,  // first half kick, drift, wrap, the list's validity test
    list_build,  // spatial sort and neighbour list build (serial but for the pair search)
    pair_loop,   // the contact law over the listed pairs
    sum_kick,    // each particle's contact sums and the second half kick
    pass_count
  };
  static constexpr const char* kPassNames[pass_count] = {"kick+drift", "list build", "pair loop",
                                                         "sums+kick"};

  std::array<double, pass_count> wall{};  // seconds
  std::array<double, pass_count> busy{};  // thread-seconds (list_build: its wall time)
  // The pair loop's busy time split: the law over the pairs that touched at
  // the build, and the pass over the others (the distance test and the law
  // for those that may touch).
  double contact_part_busy = 0.0;
  double apart_part_busy = 0.0;

  std::int64_t steps = 0;
  std::int64_t list_builds = 0;
  std::int64_t particle_steps = 0;        // mobile particles x steps
  std::int64_t contact_part_pairs = 0;    // pairs through the law in the contact part, summed over steps
  std::int64_t apart_part_scanned = 0;    // pairs distance-tested in the apart part
  std::int64_t apart_part_evaluated = 0;  // of those, pairs through the law
  std::int64_t touching_pairs = 0;        // pairs in contact after the step
  int threads = 1;                        // of the last step

  double total_wall() const {
    double sum = 0.0;
    for (double w : wall) sum += w;
    return sum;
  }
};

}  // namespace chute
