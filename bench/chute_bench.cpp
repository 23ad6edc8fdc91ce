// chute-bench: particle-steps per second and memory per particle of the
// engine, for the seed's scene (A = 20 x 10, N = 6000, flowing at 24 deg)
// and for N from 1000 to ~100000 on proportionally larger bases.
//
// Larger systems are periodic tilings of the seed's flowing state (the same
// h ~ 30 d on a base k times larger, contact histories carried over), which
// costs nothing to prepare; smaller ones are built directly on a smaller base.
// Each size is warmed up at the tilt, then timed for --steps steps.
// Figures count mobile particles only, as LAMMPS comparisons here do.
#include <fmt/core.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "chute/depth_profile.hpp"
#include "chute/scene.hpp"
#include "tiling.hpp"

namespace {

using chute::Simulation;
using chute_bench::tile;

struct Timing {
  double particle_steps_per_second;
  double bytes_per_particle;
  double steps_per_list_build;
  double sampling_fraction;  // of the run's time spent in the profiler
  // Wall ns per mobile particle-step in each pass of the step (step_account.hpp).
  std::array<double, chute::StepAccount::pass_count> pass_ns;
};

// With `profile_every` > 0, depth profiles are sampled at that interval (the
// measurement cost that the overhead figure reports).
Timing time_run(Simulation& sim, std::int64_t steps, std::int64_t profile_every = 0) {
  std::unique_ptr<chute::DepthProfiler> profiler;
  if (profile_every > 0)
    profiler = std::make_unique<chute::DepthProfiler>(
        chute::ProfileSpec{0.5, 0.0, 10 * profile_every, profile_every}, sim);
  const std::size_t builds_before = sim.neighbour_list().build_count();
  sim.reset_account();
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  Clock::duration sampling{};
  if (!profiler) {
    sim.run(steps);
  } else {
    for (std::int64_t s = 0; s < steps; ++s) {
      sim.step();
      if (!profiler->due(sim.step_count())) continue;
      const auto sample_start = Clock::now();
      profiler->sample(sim);
      if (profiler->frame_ready()) profiler->take_frame();
      sampling += Clock::now() - sample_start;
    }
  }
  const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
  const auto mobile = static_cast<double>(sim.particles().mobile_count());
  std::array<double, chute::StepAccount::pass_count> pass_ns{};
  const chute::StepAccount& account = sim.account();
  for (int pass = 0; pass < chute::StepAccount::pass_count; ++pass)
    pass_ns[static_cast<std::size_t>(pass)] =
        1e9 * account.wall[static_cast<std::size_t>(pass)] / static_cast<double>(account.particle_steps);
  return {mobile * static_cast<double>(steps) / seconds,
          static_cast<double>(sim.memory_bytes()) / static_cast<double>(sim.particles().size()),
          static_cast<double>(steps) / static_cast<double>(std::max<std::size_t>(
                                           1, sim.neighbour_list().build_count() - builds_before)),
          std::chrono::duration<double>(sampling).count() / seconds, pass_ns};
}

long peak_rss_kib() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line))
    if (line.rfind("VmHWM:", 0) == 0) return std::stol(line.substr(6));
  return -1;
}

}  // namespace

int main(int argc, char** argv) {
  std::int64_t steps = 5000;
  double warmup_time = 2.0;
  int repeat = 1;
  std::vector<std::string> sizes = {"1000", "6000", "12000", "24000", "48000", "96000"};
  CLI::App app{"Engine speed and memory per particle on the seed's chute."};
  app.add_option("--steps", steps, "timed steps per size")->check(CLI::PositiveNumber)->capture_default_str();
  app.add_option("--warmup-time", warmup_time, "flow at 24 deg before timing [tau]")->capture_default_str();
  app.add_option("--repeat", repeat, "timings per size from the same state; the best is printed")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  app.add_option("--sizes", sizes, "N values; multiples of 6000 are tilings of the seed's scene")
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);

  chute::SceneSpec seed_scene;  // A = 20 x 10, N = 6000, 24 deg, slab base
  fmt::print(stderr, "building the seed's scene (N = {}) ...\n", seed_scene.pile_count);
  Simulation seed = chute::build_scene(seed_scene);
  seed.run(static_cast<std::int64_t>(std::llround(warmup_time / seed_scene.engine.time_step)));

  fmt::print("{:>8} {:>10} {:>9} {:>14} {:>12} {:>10} {:>11}", "N", "base", "fixed", "particle-steps/s",
             "ns/particle-step", "bytes/particle", "steps/build");
  for (const char* pass : chute::StepAccount::kPassNames) fmt::print(" {:>10}", pass);
  fmt::print("\n");
  for (const std::string& size : sizes) {
    const std::int64_t n = std::stoll(size);
    Simulation sim = seed;
    if (n % seed_scene.pile_count == 0 && n > seed_scene.pile_count) {
      const auto k = n / seed_scene.pile_count;
      int tiles_x = 1, tiles_y = 1;
      while (tiles_x * tiles_y < k) (tiles_x <= tiles_y ? tiles_x : tiles_y) *= 2;
      if (tiles_x * tiles_y != k) {
        fmt::print(stderr, "skipping N = {}: {} tiles is not a power of two\n", n, k);
        continue;
      }
      sim = tile(seed, tiles_x, tiles_y);
      sim.run(200);
    } else if (n != seed_scene.pile_count) {
      chute::SceneSpec spec = seed_scene;
      spec.pile_count = n;
      const double scale = std::sqrt(static_cast<double>(n) / static_cast<double>(seed_scene.pile_count));
      spec.length_x *= scale;
      spec.length_y *= scale;
      sim = chute::build_scene(spec);
      sim.run(static_cast<std::int64_t>(std::llround(warmup_time / spec.engine.time_step)));
    }
    Timing t{0.0, 0.0, 0.0, 0.0, {}};
    for (int round = 0; round < repeat; ++round) {
      Simulation copy = sim;
      const Timing timed = time_run(copy, steps);
      if (timed.particle_steps_per_second > t.particle_steps_per_second) t = timed;
    }
    fmt::print("{:>8} {:>4.0f} x {:<4.0f} {:>9} {:>14.4g} {:>12.1f} {:>10.0f} {:>11.0f}",
               sim.particles().mobile_count(), sim.box().length_x, sim.box().length_y,
               sim.particles().fixed_count, t.particle_steps_per_second, 1e9 / t.particle_steps_per_second,
               t.bytes_per_particle, t.steps_per_list_build);
    for (double ns : t.pass_ns) fmt::print(" {:>10.1f}", ns);
    fmt::print("\n");
    std::fflush(stdout);
  }
  // Measurement cost on the seed's scene: the same steps with and without
  // depth profiles sampled every 100 steps, alternated (and in either order)
  // to share the noise; the best of each, as the least disturbed.
  double plain = 0.0, profiled = 0.0, sampling_fraction = 1.0;
  for (int round = 0; round < 6; ++round) {
    Simulation a = seed, b = seed;
    const bool plain_first = round % 2 == 0;
    if (plain_first) plain = std::max(plain, time_run(a, steps).particle_steps_per_second);
    const Timing with_profiles = time_run(b, steps, 100);
    profiled = std::max(profiled, with_profiles.particle_steps_per_second);
    sampling_fraction = std::min(sampling_fraction, with_profiles.sampling_fraction);
    if (!plain_first) plain = std::max(plain, time_run(a, steps).particle_steps_per_second);
  }
  // The difference of two noisy rates, and the profiler's own time, timed around its calls.
  fmt::print(
      "seed scene, profiles every 100 steps: {:.4g} particle-steps/s against {:.4g} without (best of 6 "
      "each): overhead {:.1f} %; time in the profiler {:.2f} % of the run\n",
      profiled, plain, 100.0 * (plain / profiled - 1.0), 100.0 * sampling_fraction);
  fmt::print("peak resident memory {:.1f} MiB\n", static_cast<double>(peak_rss_kib()) / 1024.0);
  return 0;
}
