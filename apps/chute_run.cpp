// chute-run: builds a chute scene on built-in defaults (or from options),
// runs it, shows progress on stderr and prints a summary on stdout.
// Started by mpirun (or srun), it shares the run among the ranks by domains
// (chute_mpi/domain_simulation.hpp), with the bits of one process: every
// rank builds the scene (or reads the data file), rank 0 prints and writes.
#include <fmt/core.h>
#include <unistd.h>
#ifdef CHUTE_WITH_MPI
#include <mpi.h>
#endif

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <optional>

#include "chute/accuracy.hpp"
#include "chute/errors.hpp"
#include "chute/pile_summary.hpp"
#include "chute/scene.hpp"
#include "chute_io/checkpoint.hpp"
#include "chute_io/lammps_data.hpp"
#include "chute_io/snapshot.hpp"
#ifdef CHUTE_WITH_MPI
#include "chute_mpi/domain_simulation.hpp"
#endif

namespace {

struct Options {
  chute::SceneSpec scene;
  std::string base = "slab";
  double run_time = 20.0;
  double report_every = 1.0;
  bool quiet = false;
  bool json = false;
  std::string read_data;                // start from this LAMMPS data file instead of building a scene
  std::string write_data;               // write the final state as a LAMMPS data file
  double snapshot_every = 0.0;          // [tau] between snapshots; 0: none
  std::string snapshots = "snapshots";  // the series' stem: <stem>.h5 and <stem>.xmf
  // The accuracy preset, then the values given explicitly over it.
  std::string accuracy = "paper";
  std::optional<double> time_step, k_n, skin;
  std::string contact_law = "hertz";
  std::string domains;            // KxM domains of a run under mpirun; empty: chosen for the rank count
  std::string checkpoint;         // write the state here every checkpoint_every tau and at the end
  double checkpoint_every = 0.0;  // [tau]; 0: at the end only
  std::string resume;             // go on from this checkpoint (to --time from the run's start)
};

// What a checkpoint of chute-run says about the run besides its state.
std::string checkpoint_description(const std::string& accuracy) { return "chute-run accuracy=" + accuracy; }
std::string accuracy_of(const chute_io::CheckpointInfo& info) {
  const std::string key = "accuracy=";
  const std::size_t at = info.scene_description.find(key);
  return at == std::string::npos ? "as checkpointed" : info.scene_description.substr(at + key.size());
}

// The engine's parameters: the preset's, then each one given on the command
// line. k_t follows k_n with the paper's ratio, as in a scene file.
chute::EngineParameters engine_parameters(const Options& o) {
  chute::EngineParameters chosen = o.scene.engine;
  chosen.contact.law = chute::parse_contact_law(o.contact_law);
  chute::EngineParameters p = chute::with_accuracy(chosen, chute::parse_accuracy(o.accuracy));
  if (o.time_step) p.time_step = *o.time_step;
  if (o.skin) p.skin = *o.skin;
  if (o.k_n) {
    p.contact.k_t = *o.k_n * (p.contact.k_t / p.contact.k_n);
    p.contact.k_n = *o.k_n;
  }
  return p;
}

// The run's starting state: a scene built from the options, or a LAMMPS data
// file (atom type 1 mobile, 2 base; no contact history) run with the
// options' engine parameters and tilt.
chute::Simulation initial_state(const Options& o, const chute::ProgressFn& progress, bool reporter) {
  chute::SceneSpec spec = o.scene;
  spec.base = chute::parse_base_kind(o.base);
  spec.engine = engine_parameters(o);
  if (!o.read_data.empty()) {
    chute_io::LammpsData data = chute_io::read_lammps_data(o.read_data);
    if (!o.quiet && reporter)
      fmt::print(stderr, "starting from {}: {} mobile, {} base particles, A = {} x {}\n", o.read_data,
                 data.particles.mobile_count(), data.particles.fixed_count, data.box.length_x,
                 data.box.length_y);
    return chute::Simulation(std::move(data.particles), data.box, spec.engine, spec.tilt_deg);
  }
  chute::validate(spec);
  if (!o.quiet && reporter)
    fmt::print(stderr, "building scene: A = {} x {}, N = {}, base {}, seed {}\n", spec.length_x,
               spec.length_y, spec.pile_count, o.base, spec.seed);
  return chute::build_scene(spec, progress);
}

// What the run loop asks of a run on one process and of one shared among
// MPI ranks (where each call is collective: every rank makes it).
chute::PileSummary summary_of(const chute::Simulation& sim) { return chute::summarize(sim); }
std::size_t fixed_count_of(const chute::Simulation& sim) { return sim.particles().fixed_count; }
void write_snapshot(std::optional<chute_io::SnapshotSeries>& series, const chute::Simulation& sim) {
  series->write(sim);
}
void write_data(const std::string& path, const chute::Simulation& sim) {
  chute_io::write_lammps_data(path, sim.particles(), sim.box(),
                              fmt::format("chute-run: t = {} tau, tilt {} deg", sim.time(), sim.tilt_deg()));
}
void write_checkpoint(const std::string& path, const std::string& accuracy, const chute::Simulation& sim) {
  chute_io::write_checkpoint(path, sim.state(), {checkpoint_description(accuracy), 0, 0});
}
#ifdef CHUTE_WITH_MPI
void write_checkpoint(const std::string& path, const std::string& accuracy,
                      const chute::mpi::DomainSimulation& sim) {
  const chute::SimulationState state = sim.state(0);
  if (sim.rank() == 0) chute_io::write_checkpoint(path, state, {checkpoint_description(accuracy), 0, 0});
}
chute::PileSummary summary_of(const chute::mpi::DomainSimulation& sim) { return sim.summary(); }
std::size_t fixed_count_of(const chute::mpi::DomainSimulation& sim) { return sim.fixed_count(); }
// The state gathered on rank 0 (the one holding the series), which writes it.
void write_snapshot(std::optional<chute_io::SnapshotSeries>& series,
                    const chute::mpi::DomainSimulation& sim) {
  const chute::SimulationState state = sim.state(0);
  if (series) series->write(state.particles, state.step, sim.time());
}
void write_data(const std::string& path, const chute::mpi::DomainSimulation& sim) {
  const chute::SimulationState state = sim.state(0);
  if (sim.rank() == 0)
    chute_io::write_lammps_data(
        path, state.particles, state.box,
        fmt::format("chute-run: t = {} tau, tilt {} deg", sim.time(), sim.tilt_deg()));
}
#endif

template <class Run>
void print_summary(const Run& sim, const chute::PileSummary& s, const std::string& accuracy,
                   double steps_per_second, bool json, int ranks) {
  const chute::EngineParameters& p = sim.parameters();
  if (json) {
    fmt::print(
        "{{\"time\": {}, \"steps\": {}, \"tilt_deg\": {}, \"mobile\": {}, \"fixed\": {}, "
        "\"kinetic_energy_per_particle\": {}, \"mean_vx\": {}, \"height\": {}, \"contacts\": {}, "
        "\"steps_per_second\": {}, \"particle_steps_per_second\": {}, \"accuracy\": \"{}\", \"time_step\": "
        "{}, "
        "\"contact_law\": \"{}\", \"k_n\": {}, \"k_t\": {}, \"gamma_n\": {}, \"gamma_t\": {}, \"mu\": {}, "
        "\"skin\": {}, \"ranks\": {}}}\n",
        sim.time(), sim.step_count(), sim.tilt_deg(), s.mobile_count, fixed_count_of(sim),
        s.kinetic_energy_per_particle, s.mean_velocity_x, s.height, s.contact_count, steps_per_second,
        steps_per_second * static_cast<double>(s.mobile_count), accuracy, p.time_step,
        chute::to_string(p.contact.law), p.contact.k_n, p.contact.k_t, p.contact.gamma_n, p.contact.gamma_t,
        p.contact.mu, p.skin, ranks);
    return;
  }
  fmt::print(
      "accuracy                    {} (dt {} tau, {} law, k_n {:g}, gamma_n {:.4g}, mu {}, skin {} d)\n",
      accuracy, p.time_step, chute::to_string(p.contact.law), p.contact.k_n, p.contact.gamma_n, p.contact.mu,
      p.skin);
  fmt::print("time                        {:.3f} tau ({} steps)\n", sim.time(), sim.step_count());
  fmt::print("tilt                        {:.2f} deg\n", sim.tilt_deg());
  fmt::print("particles                   {} mobile, {} in the base\n", s.mobile_count, fixed_count_of(sim));
  fmt::print("kinetic energy per particle {:.6g} m g d\n", s.kinetic_energy_per_particle);
  fmt::print("mean v_x                    {:.6g} sqrt(g d)\n", s.mean_velocity_x);
  fmt::print("pile height                 {:.3f} d\n", s.height);
  fmt::print("contacts                    {}\n", s.contact_count);
  fmt::print("speed                       {:.1f} steps/s, {:.3g} particle-steps/s{}\n", steps_per_second,
             steps_per_second * static_cast<double>(s.mobile_count),
             ranks > 1 ? fmt::format(" on {} ranks", ranks) : "");
}

// Runs `sim` up to the options' time from the run's start, with progress
// lines, snapshots, checkpoints, the summary and the data file; `reporter`
// prints and writes them (rank 0). Every interval counts from the run's
// start, so that a resumed run writes where the first would have.
template <class Run>
int run_loop(Run& sim, const Options& o, const std::string& accuracy, bool reporter, int ranks) {
  const double dt = sim.parameters().time_step;
  const auto end = static_cast<std::int64_t>(std::llround(o.run_time / dt));
  const std::int64_t first = sim.step_count();
  if (end < first)
    throw chute::InputError("time", "the run is at t = " + chute::format_number(sim.time()) +
                                        " tau already, beyond --time " + chute::format_number(o.run_time));
  auto steps_of = [&](double every) {
    return every > 0.0 ? std::max<std::int64_t>(1, std::llround(every / dt)) : std::int64_t{0};
  };
  const std::int64_t report_steps = steps_of(o.report_every);
  const std::int64_t snapshot_steps = steps_of(o.snapshot_every);
  const std::int64_t checkpoint_steps = o.checkpoint.empty() ? 0 : steps_of(o.checkpoint_every);
  std::optional<chute_io::SnapshotSeries> snapshots;
  if (snapshot_steps > 0) {
    if (reporter) snapshots.emplace(o.snapshots);
    write_snapshot(snapshots, sim);
  }
  const auto start = std::chrono::steady_clock::now();
  auto due = [](std::int64_t step, std::int64_t every) { return every > 0 && step % every == 0; };
  for (std::int64_t step = first; step < end;) {
    // Up to the next progress line, snapshot, checkpoint or the end, whichever comes first.
    std::int64_t until = std::min(end, (step / report_steps + 1) * report_steps);
    if (snapshot_steps > 0) until = std::min(until, (step / snapshot_steps + 1) * snapshot_steps);
    if (checkpoint_steps > 0) until = std::min(until, (step / checkpoint_steps + 1) * checkpoint_steps);
    sim.run(until - step);
    step = until;
    if (due(step, snapshot_steps)) write_snapshot(snapshots, sim);
    if (due(step, checkpoint_steps) && step < end) write_checkpoint(o.checkpoint, accuracy, sim);
    if (!due(step, report_steps) && step < end) continue;
    if (!o.quiet) {
      const chute::PileSummary s = summary_of(sim);
      if (reporter)
        fmt::print(stderr, "t = {:8.2f}  KE/N = {:10.4g}  <v_x> = {:9.4f}  h = {:6.2f}\n", sim.time(),
                   s.kinetic_energy_per_particle, s.mean_velocity_x, s.height);
    }
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (snapshots) {
    snapshots->close();
    if (!o.quiet)
      fmt::print(stderr, "snapshots: {} in {} (and {}), for ParaView\n", snapshots->size(),
                 snapshots->xdmf_path(), snapshots->hdf5_path());
  }
  if (!o.checkpoint.empty()) write_checkpoint(o.checkpoint, accuracy, sim);
  const chute::PileSummary summary = summary_of(sim);
  if (reporter)
    print_summary(sim, summary, accuracy, seconds > 0.0 ? static_cast<double>(end - first) / seconds : 0.0,
                  o.json, ranks);
  if (!o.write_data.empty()) write_data(o.write_data, sim);
  return 0;
}

#ifdef CHUTE_WITH_MPI
// Whether a launcher started this process as one of an MPI job: mpirun
// (Open MPI), or a PMI launcher (srun, MPICH's hydra).
bool launched_by_mpi() {
  return std::getenv("OMPI_COMM_WORLD_SIZE") != nullptr || std::getenv("PMI_SIZE") != nullptr ||
         std::getenv("PMIX_RANK") != nullptr;
}

// The built run shared among the world's ranks by the grid `domains`
// ("KxM", or chosen for the rank count); the one-process copy is let go.
chute::mpi::DomainSimulation share(chute::Simulation built, const std::string& domains, int ranks) {
  const chute::mpi::DomainGrid grid = domains.empty() ? chute::mpi::DomainGrid::for_ranks(built.box(), ranks)
                                                      : chute::mpi::DomainGrid::parse(built.box(), domains);
  return chute::mpi::DomainSimulation(MPI_COMM_WORLD, built.state(), grid);
}
#endif

int run(const Options& o, bool shared) {
  int rank = 0, ranks = 1;
#ifdef CHUTE_WITH_MPI
  if (shared) {
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    MPI_Comm_size(MPI_COMM_WORLD, &ranks);
  }
#endif
  const bool show_progress = !o.quiet && rank == 0 && isatty(fileno(stderr));
  auto progress = [&](const std::string& stage, double fraction) {
    if (show_progress) fmt::print(stderr, "\r{:<28} {:5.1f} %", stage, 100.0 * fraction);
  };
  if (!(o.run_time >= 0.0)) throw chute::InputError("time", "run time must be >= 0");
  if (!(o.report_every > 0.0)) throw chute::InputError("report-every", "must be > 0");
  if (!(o.snapshot_every >= 0.0))
    throw chute::InputError("snapshot-every", "must be >= 0 tau (0: no snapshots)");
  if (!(o.checkpoint_every >= 0.0))
    throw chute::InputError("checkpoint-every", "must be >= 0 tau (0: at the end only)");
  if (!shared && !o.domains.empty())
    throw chute::InputError("domains", "shares a run among MPI ranks: start chute-run with mpirun");
  std::string accuracy = o.accuracy;
  std::optional<chute::Simulation> built;
  if (o.resume.empty()) {
    built.emplace(initial_state(o, progress, rank == 0));
  } else {
    chute_io::CheckpointContents c = chute_io::read_checkpoint(o.resume);
    accuracy = accuracy_of(c.info);
    built.emplace(chute::Simulation::restore(std::move(c.state)));
    if (!o.quiet && rank == 0)
      fmt::print(stderr, "resuming from {} at t = {} tau (step {})\n", o.resume, built->time(),
                 built->step_count());
  }
  if (show_progress) fmt::print(stderr, "\n");
#ifdef CHUTE_WITH_MPI
  if (shared) {
    chute::mpi::DomainSimulation domains = share(std::move(*built), o.domains, ranks);
    built.reset();
    return run_loop(domains, o, accuracy, rank == 0, ranks);
  }
#endif
  return run_loop(*built, o, accuracy, true, 1);
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  CLI::App app{
      "Runs a pile of spheres down a rough inclined plane (Silbert, Landry & Grest, Phys. Fluids 15, 1, "
      "2003)."};
  app.set_version_flag("--version", std::string("chute-run ") + CHUTE_VERSION);
  app.add_option("-n,--n", o.scene.pile_count, "number of mobile particles N")->capture_default_str();
  app.add_option("--theta", o.scene.tilt_deg, "tilt angle in degrees")->capture_default_str();
  app.add_option("--time", o.run_time, "simulated time to run, in tau = sqrt(d/g)")->capture_default_str();
  app.add_option("--lx", o.scene.length_x, "base length L_x in d")->capture_default_str();
  app.add_option("--ly", o.scene.length_y, "base width L_y in d")->capture_default_str();
  app.add_option("--seed", o.scene.seed, "seed of the base and the pour")->capture_default_str();
  app.add_option("--base", o.base, "rough base: slab, monolayer or sparse")->capture_default_str();
  app.add_option("--base-diameter", o.scene.base_diameter,
                 "lambda = d_base / d of the glued spheres (monolayer, sparse)")
      ->capture_default_str();
  app.add_option("--base-area-fraction", o.scene.base_area_fraction,
                 "fraction of the plane the glued spheres cover (sparse)")
      ->capture_default_str();
  app.add_option("--polydispersity", o.scene.polydispersity, "relative half-width of the diameters")
      ->capture_default_str();
  app.add_option("--accuracy", o.accuracy, "paper, balanced or fast (docs/speed-accuracy.md)")
      ->capture_default_str();
  app.add_option("--dt", o.time_step, "time step in tau (default: the accuracy preset's; paper: 1e-4)");
  app.add_option("--kn", o.k_n, "normal stiffness k_n in m g / d (default: the preset's; paper: 2e5)");
  app.add_option("--skin", o.skin, "neighbour-list skin in d (default: the preset's; paper: 0.05)");
  app.add_option("--mu", o.scene.engine.contact.mu, "friction coefficient (0: frictionless)")
      ->capture_default_str();
  app.add_option("--contact-law", o.contact_law,
                 "hertz (the paper's) or linear (spring-dashpot, LAMMPS' gran/hooke/history)")
      ->check(CLI::IsMember({"hertz", "linear"}))
      ->capture_default_str();
  app.add_option("--report-every", o.report_every, "progress line interval in tau")->capture_default_str();
  app.add_option("--read-data", o.read_data, "start from a LAMMPS data file (atom type 1 mobile, 2 base)");
  app.add_option("--write-data", o.write_data, "write the final state as a LAMMPS data file");
  app.add_option("--snapshot-every", o.snapshot_every,
                 "tau between snapshots of every particle (a series ParaView opens; 0: none)")
      ->capture_default_str();
  app.add_option("--snapshots", o.snapshots, "the snapshot series' stem: STEM.h5 and STEM.xmf")
      ->capture_default_str();
  app.add_option("--domains", o.domains,
                 "under mpirun: the grid of domains KxM in x and y (default: the one cutting the least)");
  app.add_option("--checkpoint", o.checkpoint,
                 "write the run's state to this file (HDF5) every --checkpoint-every tau and at the end");
  app.add_option("--checkpoint-every", o.checkpoint_every, "tau between checkpoints (0: at the end only)")
      ->capture_default_str();
  auto* resume = app.add_option("--resume", o.resume,
                                "go on from this checkpoint up to --time (from the run's start); the "
                                "checkpoint holds the scene and the engine's parameters");
  // The checkpoint holds the scene and the engine: options that would set
  // them again are refused with it, not silently dropped.
  for (const char* scene_option :
       {"--n", "--theta", "--lx", "--ly", "--seed", "--base", "--base-diameter", "--base-area-fraction",
        "--polydispersity", "--accuracy", "--dt", "--kn", "--skin", "--mu", "--contact-law", "--read-data"})
    resume->excludes(app.get_option(scene_option));
  app.add_flag("-q,--quiet", o.quiet, "no progress output");
  app.add_flag("--json", o.json, "print the summary as one JSON object");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version exit 0; every bad command line exits 2 (README).
    return app.exit(e) == 0 ? 0 : 2;
  }
  bool shared = false;
  int rank = 0;
#ifdef CHUTE_WITH_MPI
  shared = launched_by_mpi();
  if (shared) {
    MPI_Init(&argc, &argv);
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  }
#endif
  // Bad input and a failed integration are found by every rank alike (the
  // shared run decides them together, and what one rank meets alone it makes
  // every rank's: PeerFailure): the lowest rank with an error of its own says
  // it, and all exit with the worst code. A file that cannot be written may
  // be one rank's alone while the others wait in a collective: that aborts.
  int code = 0;
  std::string message;
  try {
    code = run(o, shared);
#ifdef CHUTE_WITH_MPI
  } catch (const chute::mpi::PeerFailure&) {
    code = 2;
#endif
  } catch (const chute::InputError& e) {
    message = fmt::format("chute-run: invalid input: {}", e.what());
    code = 2;
  } catch (const chute::IntegrationError& e) {
    message = fmt::format("chute-run: integration failed: {}", e.what());
    code = 3;
  } catch (const std::exception& e) {  // files that cannot be read or written
    message = fmt::format("chute-run: {}{}", shared ? fmt::format("rank {}: ", rank) : "", e.what());
    code = 1;
  }
#ifdef CHUTE_WITH_MPI
  if (shared) {
    if (code == 1) {
      fmt::print(stderr, "{}\n", message);
      MPI_Abort(MPI_COMM_WORLD, 1);
    }
    int speaker = message.empty() ? std::numeric_limits<int>::max() : rank;
    MPI_Allreduce(MPI_IN_PLACE, &speaker, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
    MPI_Allreduce(MPI_IN_PLACE, &code, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
    if (rank == speaker) fmt::print(stderr, "{}\n", message);
    MPI_Finalize();
    return code;
  }
#endif
  if (!message.empty()) fmt::print(stderr, "{}\n", message);
  return code;
}
