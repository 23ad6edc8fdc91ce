// What one depth-profile sample costs, on one thread and on several, from a
// saved state (chute-step-account's states): the wall time of
// DepthProfiler::sample per mobile particle, rounds alternated between the
// thread counts in one run, and each count's ratio against one thread. One
// thread is the serial loop in id order that every thread count must equal
// bit for bit (test_threads), so the ratio is what the parallel sums gain.
//   chute-profile-cost --state bench/step-account-states/longbase-t500.h5 --threads 1,2
#include <fmt/format.h>
#include <omp.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>
#include <vector>

#include "chute/depth_profile.hpp"
#include "chute/simulation.hpp"
#include "chute_io/checkpoint.hpp"

namespace {

double seconds_per_sample(const chute::Simulation& sim, int samples) {
  chute::DepthProfiler profiler(chute::ProfileSpec{.window = 1000000, .every = 1}, sim);
  profiler.sample(sim);  // faults its bins in
  const auto start = std::chrono::steady_clock::now();
  for (int s = 0; s < samples; ++s) profiler.sample(sim);
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() / samples;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Wall time of one depth-profile sample, by thread count"};
  std::string state_path;
  std::vector<int> threads{1, 2};
  int samples = 50, rounds = 3;
  app.add_option("--state", state_path, "a checkpoint (.h5) to sample")->required()->check(CLI::ExistingFile);
  app.add_option("--threads", threads, "thread counts, alternated")->delimiter(',')->check(CLI::Range(1, 64));
  app.add_option("--samples", samples, "samples per round")->check(CLI::Range(1, 100000));
  app.add_option("--rounds", rounds, "rounds")->check(CLI::Range(1, 100));
  CLI11_PARSE(app, argc, argv);

  chute::Simulation sim = chute::Simulation::restore(chute_io::read_checkpoint(state_path).state);
  sim.step();  // a restored state's pairs hold no results until a step evaluates them
  const double mobile = static_cast<double>(sim.particles().mobile_count());
  std::map<int, std::vector<double>> times;
  for (int r = 0; r < rounds; ++r)
    for (int t : threads) {
      omp_set_num_threads(t);
      times[t].push_back(seconds_per_sample(sim, samples));
    }
  fmt::print("state {} (N = {:.0f} mobile), {} samples per round, {} rounds\n", state_path, mobile, samples,
             rounds);
  fmt::print("{:>8} {:>14} {:>14} {:>18}\n", "threads", "ms/sample", "ns/particle", "vs 1 thread");
  const auto best = [](const std::vector<double>& v) { return *std::min_element(v.begin(), v.end()); };
  const double one = times.contains(1) ? best(times[1]) : 0.0;
  for (const auto& [t, v] : times) {
    std::string rounds_text;
    for (double s : v) rounds_text += fmt::format(" {:.2f}", 1e3 * s);
    fmt::print("{:>8} {:>14.3f} {:>14.2f} {:>18}   rounds (ms):{}\n", t, 1e3 * best(v),
               1e9 * best(v) / mobile, one > 0.0 ? fmt::format("{:.2f}x", one / best(v)) : "-", rounds_text);
  }
  return 0;
}
