// chute-step-account: where a step's time goes, by the engine's own timers
// (engine/chute/step_account.hpp), for the states the campaigns run:
//   chute2000  the standard chute, N = 2000 on 20 x 10 (h ~ 10 d) at 24 deg
//   thick6000  the seed's chute, N = 6000 on 20 x 10 (h ~ 30 d) at 24 deg
//   longbase   the long base, 200 x 10 (h ~ 50 d): a flowing 20 x 10 pile of
//              11459 tiled ten times along x (N = 114590)
// Each state is prepared once at `fast` (built, then flowed at 24 deg for
// --flow-time tau) and kept as a checkpoint in --states (and as a LAMMPS
// data file beside it, for timing other builds and LAMMPS from the same
// doubles: bench/compare_lammps.sh --data, chute-run --read-data); every accuracy
// preset and thread count is then timed from that same state, for
// --tau of simulated time after a short warm-up. One line per run:
// the cost of each pass in ns per mobile particle-step of wall time, the
// waits at the passes' ends, and what the list did. With --trace-every and
// --profile-every the run also measures as chuted does (a trace: the pile
// summary; a depth-profile sample), and the column `measure` is their wall
// time (the long base's campaign: --trace-every 8 --profile-every 20).
#include <fmt/core.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "chute/accuracy.hpp"
#include "chute/depth_profile.hpp"
#include "chute/pile_summary.hpp"
#include "chute/scene.hpp"
#include "chute/work_split.hpp"
#include "chute_io/checkpoint.hpp"
#include "chute_io/lammps_data.hpp"
#include "tiling.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif

namespace {

struct CaseSpec {
  const char* name;
  std::int64_t pile_count;
  int tiles_x;
};
constexpr CaseSpec kCases[] = {{"chute2000", 2000, 1}, {"thick6000", 6000, 1}, {"longbase", 11459, 10}};

struct Options {
  std::vector<std::string> cases = {"chute2000", "thick6000", "longbase"};
  std::vector<std::string> presets = {"paper", "fast"};
  std::vector<int> threads = {1, 2};
  std::string states = "bench/step-account-states";
  double flow_time = 500.0;
  double tau = 2.0;
  double paper_tau = 0.2;
  double skin = 0.0;               // > 0: this skin instead of the preset's
  std::int64_t trace_every = 0;    // steps between pile summaries (0: none)
  std::int64_t profile_every = 0;  // steps between depth-profile samples (0: none)
};

const CaseSpec& case_named(const std::string& name) {
  for (const CaseSpec& c : kCases)
    if (name == c.name) return c;
  throw std::invalid_argument("unknown case '" + name + "' (chute2000, thick6000 or longbase)");
}

void set_threads(int threads) {
#ifdef _OPENMP
  omp_set_num_threads(threads);
#else
  (void)threads;
#endif
}

// The case's flowing state at `fast`, from the cache or prepared now; its
// LAMMPS data file is written beside it when missing.
chute::SimulationState flowing_state(const CaseSpec& c, const Options& o) {
  const std::string stem = fmt::format("{}/{}-t{}", o.states, c.name, o.flow_time);
  chute::SimulationState state;
  if (std::filesystem::exists(stem + ".h5")) {
    state = chute_io::read_checkpoint(stem + ".h5").state;
  } else {
    chute::SceneSpec spec;
    spec.pile_count = c.pile_count;
    spec.tilt_deg = 24.0;
    spec.engine = chute::with_accuracy(spec.engine, chute::Accuracy::fast);
    fmt::print(stderr, "{}: building N = {} on 20 x 10 and flowing {} tau at fast...\n", c.name, c.pile_count,
               o.flow_time);
    chute::Simulation sim = chute::build_scene(spec);
    sim.run(std::llround(o.flow_time / spec.engine.time_step));
    if (c.tiles_x > 1) sim = chute_bench::tile(sim, c.tiles_x, 1);
    std::filesystem::create_directories(o.states);
    chute_io::write_checkpoint(stem + ".h5", sim.state(), {});
    state = sim.state();
  }
  if (!std::filesystem::exists(stem + ".data"))
    chute_io::write_lammps_data(
        stem + ".data", state.particles, state.box,
        fmt::format("chute-step-account {} after {} tau at 24 deg", c.name, o.flow_time));
  return state;
}

void print_header() {
  fmt::print("{:<10} {:<6} {:>5} {:>3} {:>8} {:>9}", "case", "preset", "skin", "thr", "s/tau", "ns/p-step");
  for (const char* name : chute::StepAccount::kPassNames) fmt::print(" {:>10}", name);
  fmt::print(" {:>7}", "measure");
  fmt::print(" {:>7} {:>7} {:>7} {:>8} {:>8} {:>7} {:>7}\n", "wait", "law-c", "apart", "steps/bd", "contacts",
             "cand", "tested");
}

// ns per mobile particle-step.
double per_particle_step(double seconds, const chute::StepAccount& a) {
  return 1e9 * seconds / static_cast<double>(a.particle_steps);
}

void time_one(const CaseSpec& c, const chute::SimulationState& flowing, const std::string& preset,
              int threads, const Options& o) {
  chute::SimulationState state = flowing;
  const chute::Accuracy accuracy = chute::parse_accuracy(preset);
  state.parameters = chute::with_accuracy(state.parameters, accuracy);
  if (o.skin > 0.0) state.parameters.skin = o.skin;
  set_threads(threads);
  chute::Simulation sim = chute::Simulation::restore(std::move(state));
  const double dt = sim.parameters().time_step;
  const double tau = accuracy == chute::Accuracy::paper ? o.paper_tau : o.tau;
  const auto steps = std::max<std::int64_t>(1, std::llround(tau / dt));
  sim.run(std::max<std::int64_t>(20, steps / 10));  // warm-up: caches, thread parts
  sim.reset_account();
  chute::ProfileSpec profile;
  if (o.profile_every > 0) {
    profile.every = o.profile_every;
    profile.window = 5 * o.profile_every;
  }
  chute::DepthProfiler profiler(profile, sim);
  double measure = 0.0;
  double checksum = 0.0;  // read, so that no measurement is optimised away
  for (std::int64_t s = 0; s < steps; ++s) {
    sim.step();
    const std::int64_t step = sim.step_count();
    const bool trace = o.trace_every > 0 && step % o.trace_every == 0;
    const bool sample = o.profile_every > 0 && profiler.due(step);
    if (!trace && !sample) continue;
    const double start = chute::wall_seconds();
    if (sample) {
      profiler.sample(sim);
      if (profiler.frame_ready()) checksum += profiler.take_frame().volume_fraction.at(0);
    }
    if (trace) checksum += chute::summarize(sim).kinetic_energy_per_particle;
    measure += chute::wall_seconds() - start;
  }
  if (!std::isfinite(checksum)) throw std::runtime_error("a measurement is not finite");
  const chute::StepAccount& a = sim.account();
  const double wall = a.total_wall() + measure;
  double wait = 0.0;
  for (int p = 0; p < chute::StepAccount::pass_count; ++p)
    if (p != chute::StepAccount::list_build) wait += a.wall[p] * a.threads - a.busy[p];
  wait /= a.threads;  // wall-time equivalent
  const double mobile = static_cast<double>(sim.particles().mobile_count());
  const auto per_step = [&](std::int64_t count) {
    return static_cast<double>(count) / static_cast<double>(a.steps) / mobile;
  };
  fmt::print("{:<10} {:<6} {:>5.3g} {:>3} {:>8.4g} {:>9.1f}", c.name, preset, sim.parameters().skin,
             a.threads, wall / (static_cast<double>(a.steps) * dt), per_particle_step(wall, a));
  for (int p = 0; p < chute::StepAccount::pass_count; ++p)
    fmt::print(" {:>10.1f}", per_particle_step(a.wall[p], a));
  fmt::print(" {:>7.1f}", per_particle_step(measure, a));
  fmt::print(" {:>7.1f} {:>7.1f} {:>7.1f} {:>8.1f} {:>8.2f} {:>7.2f} {:>7.3f}\n", per_particle_step(wait, a),
             per_particle_step(a.contact_part_busy / a.threads, a),
             per_particle_step(a.apart_part_busy / a.threads, a),
             static_cast<double>(a.steps) / static_cast<double>(std::max<std::int64_t>(1, a.list_builds)),
             per_step(a.touching_pairs), per_step(a.contact_part_pairs + a.apart_part_scanned),
             static_cast<double>(a.apart_part_evaluated) /
                 static_cast<double>(std::max<std::int64_t>(1, a.apart_part_scanned)));
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  CLI::App app{"Where a step's time goes, per pass, for the campaigns' states and presets"};
  app.add_option("--cases", o.cases, "chute2000, thick6000, longbase")->capture_default_str();
  app.add_option("--presets", o.presets, "accuracy presets to time")->capture_default_str();
  app.add_option("--threads", o.threads, "thread counts to time")->capture_default_str();
  app.add_option("--states", o.states, "folder of the prepared states (made when missing)")
      ->capture_default_str();
  app.add_option("--flow-time", o.flow_time, "flow at 24 deg at fast before the state is kept [tau]")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--tau", o.tau, "simulated time per timed run [tau]")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--paper-tau", o.paper_tau, "simulated time per timed run at the paper setting [tau]")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--skin", o.skin, "this skin [d] instead of each preset's")->check(CLI::PositiveNumber);
  app.add_option("--trace-every", o.trace_every, "steps between pile summaries, as chuted's trace (0: none)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--profile-every", o.profile_every, "steps between depth-profile samples (0: none)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  try {
    std::vector<std::pair<const CaseSpec*, chute::SimulationState>> states;
    for (const std::string& name : o.cases) {
      const CaseSpec& c = case_named(name);
      set_threads(2);
      states.emplace_back(&c, flowing_state(c, o));
    }
    print_header();
    for (const auto& [c, state] : states)
      for (const std::string& preset : o.presets)
        for (int threads : o.threads) time_one(*c, state, preset, threads, o);
  } catch (const std::exception& e) {
    fmt::print(stderr, "chute-step-account: {}\n", e.what());
    return 1;
  }
  return 0;
}
