// chute-physics-costs: what each piece of physics and measurement costs, on
// the seed's flowing chute (A = 20 x 10, N = 6000, 24 deg), each variant
// timed from the same state in the same run, in alternated rounds (the best
// round of each is printed, with its ratio to the paper's setting):
//
//   paper                the seed's Hertzian law with friction; all spheres
//                        alike, so the pairs share two rows of constants
//   per-pair constants   the same with one base sphere 1 ulp larger: every
//                        pair then carries its own constants, as a
//                        polydisperse scene's do (the physics is unchanged)
//   frictionless         mu = 0: no tangential history, force or torque
//   linear               the linear spring-dashpot law, friction on
//   linear frictionless
//   + profile & trace    the paper's setting with a depth profile sampled and
//                        a pile summary taken every 100 steps (the service's
//                        defaults)
//
// Variants other than the measurement one change the dynamics, so a short
// run (--steps) from the common state keeps the flows comparable.
#include <fmt/core.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "chute/depth_profile.hpp"
#include "chute/pile_summary.hpp"
#include "chute/scene.hpp"
#include "chute/simulation.hpp"

namespace {

using chute::EngineParameters;
using chute::Simulation;

struct Variant {
  std::string name;
  // The simulation to time, made from the common state.
  std::function<Simulation(const Simulation&)> make;
  bool measured = false;  // sample a profile and a summary every 100 steps
  double best = 0.0;      // particle-steps per second, best round
  std::size_t builds = 0;
};

Simulation with_parameters(const Simulation& from, EngineParameters p) {
  return Simulation(from.particles(), from.box(), p, from.tilt_deg(), from.contacts());
}

double time_variant(const Variant& v, const Simulation& state, std::int64_t steps, std::size_t& builds) {
  Simulation sim = v.make(state);
  chute::DepthProfiler profiler(chute::ProfileSpec{0.5, 0.0, 1000, 100}, sim);
  const std::size_t builds_before = sim.neighbour_list().build_count();
  const auto start = std::chrono::steady_clock::now();
  if (!v.measured) {
    sim.run(steps);
  } else {
    double kinetic = 0.0;  // kept, so that the summary is not optimised away
    for (std::int64_t s = 0; s < steps; s += 100) {
      sim.run(100);
      profiler.sample(sim);
      if (profiler.frame_ready()) profiler.take_frame();
      kinetic += chute::summarize(sim).kinetic_energy_per_particle;
    }
    if (!std::isfinite(kinetic)) fmt::print(stderr, "non-finite kinetic energy\n");
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  builds = sim.neighbour_list().build_count() - builds_before;
  return static_cast<double>(sim.particles().mobile_count()) * static_cast<double>(steps) / seconds;
}

}  // namespace

int main(int argc, char** argv) {
  std::int64_t steps = 3000;
  int rounds = 3;
  double warmup_time = 2.0;
  CLI::App app{"The cost of each piece of physics and measurement on the seed's chute."};
  app.add_option("--steps", steps, "timed steps per variant and round")
      ->check(CLI::Range(std::int64_t{100}, std::int64_t{10'000'000}))
      ->capture_default_str();
  app.add_option("--rounds", rounds, "alternated rounds; the best of each variant is printed")
      ->check(CLI::Range(1, 100))
      ->capture_default_str();
  app.add_option("--warmup-time", warmup_time, "flow at 24 deg before timing [tau]")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  steps = (steps + 99) / 100 * 100;  // whole sampling intervals

  chute::SceneSpec scene;  // the seed's: N = 6000 on 20 x 10 at 24 deg, slab base, monodisperse
  fmt::print(stderr, "building the seed's scene (N = {}) ...\n", scene.pile_count);
  Simulation state = chute::build_scene(scene);
  state.run(std::llround(warmup_time / scene.engine.time_step));

  const EngineParameters paper = state.parameters();
  auto law = [paper](chute::ContactLaw kind, double mu) {
    EngineParameters p = paper;
    p.contact.law = kind;
    p.contact.mu = mu;
    return p;
  };
  std::vector<Variant> variants = {
      {"paper", [](const Simulation& s) { return s; }},
      {"per-pair constants",
       [](const Simulation& s) {
         chute::Particles p = s.particles();
         p.diameter[0] = std::nextafter(p.diameter[0], 2.0);  // a base sphere
         return Simulation(std::move(p), s.box(), s.parameters(), s.tilt_deg(), s.contacts());
       }},
      {"frictionless",
       [=](const Simulation& s) { return with_parameters(s, law(chute::ContactLaw::hertz, 0.0)); }},
      {"linear",
       [=](const Simulation& s) { return with_parameters(s, law(chute::ContactLaw::linear, 0.5)); }},
      {"linear frictionless",
       [=](const Simulation& s) { return with_parameters(s, law(chute::ContactLaw::linear, 0.0)); }},
      {"+ profile & trace", [](const Simulation& s) { return s; }, true},
  };
  for (int r = 0; r < rounds; ++r)
    for (Variant& v : variants) {
      const double rate = time_variant(v, state, steps, v.builds);
      if (rate > v.best) v.best = rate;
    }

  int threads = 1;
#ifdef _OPENMP
  threads = omp_get_max_threads();
#endif
  fmt::print(
      "seed's scene, N = {} mobile, {} steps per variant, best of {} alternated rounds, {} thread(s)\n",
      state.particles().mobile_count(), steps, rounds, threads);
  fmt::print("{:<22} {:>16} {:>10} {:>12}\n", "variant", "particle-steps/s", "vs paper", "list builds");
  for (const Variant& v : variants)
    fmt::print("{:<22} {:>16.4g} {:>10.3f} {:>12}\n", v.name, v.best, v.best / variants[0].best, v.builds);
  return 0;
}
