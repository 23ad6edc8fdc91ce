// chute-thread-costs: what the machine charges two threads for working
// together, the floor under every parallel pass of a step: opening and
// closing an OpenMP parallel region, one barrier, and one cache line sent
// from one core to the other and back (a flag passed between two threads).
// A step opens three regions, and every pair whose two particles belong to
// different threads moves its lines between the cores (BENCHMARKS.md).
#include <fmt/core.h>
#include <omp.h>

#include <CLI/CLI.hpp>
#include <atomic>

int main(int argc, char** argv) {
  int repeats = 100000;
  int rounds = 3;
  CLI::App app{"The cost of a parallel region, a barrier and a cache line's round trip, two threads"};
  app.add_option("--repeats", repeats, "regions, barriers and round trips per round")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--rounds", rounds, "rounds, one line each")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  fmt::print("{:>5} {:>12} {:>12} {:>18}\n", "round", "region [us]", "barrier [us]", "line round trip [ns]");
  for (int round = 1; round <= rounds; ++round) {
    std::atomic<int> seen{0};
    const double t0 = omp_get_wtime();
    for (int i = 0; i < repeats; ++i) {
#pragma omp parallel num_threads(2)
      seen.fetch_add(1, std::memory_order_relaxed);
    }
    const double t1 = omp_get_wtime();
#pragma omp parallel num_threads(2)
    for (int i = 0; i < repeats; ++i) {
#pragma omp barrier
    }
    const double t2 = omp_get_wtime();
    std::atomic<int> turn{0};
#pragma omp parallel num_threads(2)
    {
      const int me = omp_get_thread_num();
      // A team of one (a thread limit) would wait for itself forever.
      for (int i = 0; i < repeats && omp_get_num_threads() == 2; ++i) {
        while (turn.load(std::memory_order_acquire) != me) {
        }
        turn.store(1 - me, std::memory_order_release);
      }
    }
    const double t3 = omp_get_wtime();
    if (seen.load() < repeats) fmt::print(stderr, "only {} of {} regions ran\n", seen.load(), repeats);
    fmt::print("{:>5} {:>12.2f} {:>12.2f} {:>18.0f}\n", round, 1e6 * (t1 - t0) / repeats,
               1e6 * (t2 - t1) / repeats, 1e9 * (t3 - t2) / repeats);
  }
  return 0;
}
