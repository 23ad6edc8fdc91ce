#pragma once
// How the threads share a step's loops. Static schedules keep each thread on
// the particles and pairs it had last step (its cache), but an equal split
// makes the faster thread wait whenever one core runs slower (a busy
// neighbour, an unequal core: on two cores this cost ~15 % of each thread's
// time, BENCHMARKS.md). So each thread gets a contiguous part sized by its
// measured speed: its share of the items over its busy time in the last
// steps, smoothed. Results never depend on the split (each item writes only
// its own slots, and every reduction is exact in any order), so timing
// noise changes only the speed.
#include <algorithm>
#include <array>
#include <chrono>
#include <cstddef>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace chute {

// The calling thread's number and its team's size (0 and 1 without OpenMP).
inline int thread_index() {
#ifdef _OPENMP
  return omp_get_thread_num();
#else
  return 0;
#endif
}
inline int thread_count() {
#ifdef _OPENMP
  return omp_get_num_threads();
#else
  return 1;
#endif
}
// The most threads a parallel region started now may have.
inline int max_thread_count() {
#ifdef _OPENMP
  return omp_get_max_threads();
#else
  return 1;
#endif
}
inline double wall_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

class WorkSplit {
 public:
  static constexpr int kMaxThreads = 64;

  struct Part {
    std::size_t begin, end;
  };

  // Thread t's part of `count` items shared by n threads. Parts are
  // contiguous, in thread order, and cover [0, count) exactly.
  Part part(std::size_t count, int t, int n) const {
    if (n != threads_ || n > kMaxThreads) return equal_part(count, t, n);
    return {boundary(count, t), boundary(count, t + 1)};
  }

  // Seconds thread t spent on its parts since the last rebalance (each
  // thread writes only its own slot).
  void add_busy(int t, double seconds) {
    if (t >= 0 && t < kMaxThreads) busy_[static_cast<std::size_t>(t)] += seconds;
  }

  // Between steps, on one thread: resizes the parts towards each thread's
  // measured speed, or to equal parts when the thread count changed.
  void rebalance(int n) {
    if (n < 1 || n > kMaxThreads) return;
    if (n != threads_) {
      threads_ = n;
      share_.fill(0.0);
      for (int t = 0; t < n; ++t) share_[static_cast<std::size_t>(t)] = 1.0 / n;
    } else {
      std::array<double, kMaxThreads> speed{};
      double total = 0.0;
      for (int t = 0; t < n; ++t) {
        const auto k = static_cast<std::size_t>(t);
        if (!(busy_[k] > 0.0)) {  // nothing measured: keep the parts
          busy_.fill(0.0);
          return;
        }
        speed[k] = share_[k] / busy_[k];
        total += speed[k];
      }
      for (int t = 0; t < n; ++t) {
        const auto k = static_cast<std::size_t>(t);
        // Smoothed, and no thread below a quarter of an equal part, so that
        // one noisy step cannot starve a thread of work and of measurements.
        const double target = std::max(speed[k] / total, 0.25 / n);
        share_[k] = (1.0 - kSmoothing) * share_[k] + kSmoothing * target;
      }
      double sum = 0.0;
      for (int t = 0; t < n; ++t) sum += share_[static_cast<std::size_t>(t)];
      for (int t = 0; t < n; ++t) share_[static_cast<std::size_t>(t)] /= sum;
    }
    cumulative_[0] = 0.0;
    for (int t = 0; t < n; ++t)
      cumulative_[static_cast<std::size_t>(t) + 1] =
          cumulative_[static_cast<std::size_t>(t)] + share_[static_cast<std::size_t>(t)];
    busy_.fill(0.0);
  }

  double share(int t) const { return t < threads_ ? share_[static_cast<std::size_t>(t)] : 0.0; }

 private:
  static constexpr double kSmoothing = 0.1;  // weight of the last step's speeds

  static Part equal_part(std::size_t count, int t, int n) {
    const auto threads = static_cast<std::size_t>(n), thread = static_cast<std::size_t>(t);
    return {count * thread / threads, count * (thread + 1) / threads};
  }
  std::size_t boundary(std::size_t count, int t) const {
    if (t >= threads_) return count;
    const auto at =
        static_cast<std::size_t>(static_cast<double>(count) * cumulative_[static_cast<std::size_t>(t)]);
    return std::min(at, count);
  }

  int threads_ = 0;
  std::array<double, kMaxThreads> share_{};
  std::array<double, kMaxThreads + 1> cumulative_{};
  std::array<double, kMaxThreads> busy_{};
};

}  // namespace chute
