// Our half of the LAMMPS comparison (compare_lammps.sh runs the other half):
// builds the seed's scene, lets it flow for a warm-up at the tilt, writes the
// state as a LAMMPS data file, and times our engine from that very file, so
// that both codes start from the same doubles and, as a LAMMPS data file
// holds no contact history, both with zero tangential displacements.
//
// Prints one line:
//   chute particle_steps_per_s=<x> seconds=<y> steps=<S> particles=<mobile> mean_vx=<v> mean_vx_start=<v0>
// with particle steps counted over mobile particles only, and, for the
// physics check against LAMMPS' thermo output, `trace step=<s> mean_vx=<v>`
// every --trace-every steps (LAMMPS' thermo interval; 0: none).
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <string>

#include "chute/scene.hpp"
#include "chute/simulation.hpp"
#include "chute_io/lammps_data.hpp"
#include "peer_options.hpp"

namespace {

struct Options : PeerModelOptions {
  std::int64_t pile_count = 6000;
  double length_x = 20.0;
  double length_y = 10.0;
  double tilt_deg = 24.0;
  std::uint64_t seed = 1;
  std::string base = "slab";
  double warmup_time = 2.0;
  std::string data_path = "lammps_peer.data";
  bool reuse_data = false;
};

void add_options(CLI::App& app, Options& o) {
  app.add_option("--n", o.pile_count, "mobile particles")->capture_default_str();
  app.add_option("--lx", o.length_x, "box length L_x [d]")->capture_default_str();
  app.add_option("--ly", o.length_y, "box length L_y [d]")->capture_default_str();
  app.add_option("--theta", o.tilt_deg, "tilt [degrees]")->capture_default_str();
  app.add_option("--seed", o.seed, "scene seed")->capture_default_str();
  app.add_option("--base", o.base, "rough base")
      ->check(CLI::IsMember({"slab", "monolayer"}))
      ->capture_default_str();
  app.add_option("--warmup-time", o.warmup_time, "flow at the tilt before the state is written [tau]")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  add_model_options(app, o);
  app.add_option("--data", o.data_path, "LAMMPS data file to write")->capture_default_str();
  app.add_flag("--reuse-data", o.reuse_data,
               "time from the existing --data file instead of building and writing a new state");
}

chute::SceneSpec scene_spec(const Options& o) {
  chute::SceneSpec spec;
  spec.pile_count = o.pile_count;
  spec.length_x = o.length_x;
  spec.length_y = o.length_y;
  spec.tilt_deg = o.tilt_deg;
  spec.seed = o.seed;
  spec.base = chute::parse_base_kind(o.base);
  spec.engine.contact.law = chute::parse_contact_law(o.law);
  spec.engine.contact.mu = o.mu;
  return spec;
}

double mean_vx(const chute::Particles& p) {
  double sum = 0.0;
  for (std::size_t i = p.fixed_count; i < p.size(); ++i) sum += p.velocity[i].x();
  return sum / static_cast<double>(p.mobile_count());
}

std::string title(const Options& o, double time) {
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "chute-lammps-peer: N=%lld Lx=%g Ly=%g theta=%g seed=%llu base=%s law=%s mu=%g t=%g tau",
                static_cast<long long>(o.pile_count), o.length_x, o.length_y, o.tilt_deg,
                static_cast<unsigned long long>(o.seed), o.base.c_str(), o.law.c_str(), o.mu, time);
  return buf;
}

// The warm-up state, written to the data file.
void prepare_state(const Options& o, const chute::SceneSpec& spec) {
  std::fprintf(stderr, "building the scene (N = %lld, base %s)...\n", static_cast<long long>(o.pile_count),
               o.base.c_str());
  chute::Simulation sim = chute::build_scene(spec);
  const auto warmup_steps = static_cast<std::int64_t>(std::llround(o.warmup_time / spec.engine.time_step));
  sim.run(warmup_steps);
  std::fprintf(stderr,
               "after %lld warm-up steps at %g degrees: %zu base + %zu mobile particles, mean v_x %.6g\n",
               static_cast<long long>(warmup_steps), o.tilt_deg, sim.particles().fixed_count,
               sim.particles().mobile_count(), mean_vx(sim.particles()));
  chute_io::write_lammps_data(o.data_path, sim.particles(), sim.box(), title(o, sim.time()));
}

// Runs in chunks of `trace_every` steps; a mean over the mobile particles
// per chunk costs nothing next to the chunk itself.
void run_traced(chute::Simulation& sim, std::int64_t steps, std::int64_t trace_every) {
  const std::int64_t chunk = trace_every > 0 ? trace_every : steps;
  for (std::int64_t done = 0; done < steps;) {
    const std::int64_t n = std::min(chunk, steps - done);
    sim.run(n);
    done += n;
    if (trace_every > 0)
      std::printf("trace step=%lld mean_vx=%.15g\n", static_cast<long long>(done), mean_vx(sim.particles()));
  }
}

void time_from_file(const Options& o, const chute::SceneSpec& spec) {
  chute_io::LammpsData state = chute_io::read_lammps_data(o.data_path);
  chute::Simulation sim(std::move(state.particles), state.box, spec.engine, o.tilt_deg);
  const double vx_start = mean_vx(sim.particles());
  const std::size_t builds_start = sim.neighbour_list().build_count();
  const auto start = std::chrono::steady_clock::now();
  run_traced(sim, o.steps, o.trace_every);
  const std::chrono::duration<double> elapsed = std::chrono::steady_clock::now() - start;
  const std::size_t mobile = sim.particles().mobile_count();
  const double rate = static_cast<double>(mobile) * static_cast<double>(o.steps) / elapsed.count();
  std::printf(
      "chute particle_steps_per_s=%.6g seconds=%.6g steps=%lld particles=%zu mean_vx=%.15g "
      "mean_vx_start=%.15g list_builds=%zu\n",
      rate, elapsed.count(), static_cast<long long>(o.steps), mobile, mean_vx(sim.particles()), vx_start,
      sim.neighbour_list().build_count() - builds_start);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Writes a flowing chute state as a LAMMPS data file and times our engine from it"};
  Options options;
  add_options(app, options);
  CLI11_PARSE(app, argc, argv);
  try {
    const chute::SceneSpec spec = scene_spec(options);
    if (!options.reuse_data) prepare_state(options, spec);
    time_from_file(options, spec);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "chute-lammps-peer: %s\n", e.what());
    return 1;
  }
  return 0;
}
