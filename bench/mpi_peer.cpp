// Our half of the LAMMPS comparison as K MPI ranks (compare_lammps.sh
// --ours-ranks K starts it under mpirun): times the run shared among the
// ranks from the data file that chute-lammps-peer wrote, with the same
// model and the same printed line, and adds what the ranks exchanged:
//   chute particle_steps_per_s=<x> seconds=<y> steps=<S> particles=<mobile> mean_vx=<v> mean_vx_start=<v0>
//         list_builds=<b> ranks=<K> domains=<KxM> ghosts_per_rank=<g> ghost_bytes_per_step=<B>
//         rebuild_bytes_per_step=<R> communication_fraction=<f>
// with the byte counts summed over the ranks, and `trace step=<s>
// mean_vx=<v>` every --trace-every steps. Rank 0 prints.
#include <mpi.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <string>

#include "chute/simulation.hpp"
#include "chute_io/lammps_data.hpp"
#include "chute_mpi/domain_simulation.hpp"
#include "peer_options.hpp"

namespace {

struct Options : PeerModelOptions {
  std::string data_path = "lammps_peer.data";
  double tilt_deg = 24.0;
  std::string domains;
};

double mean_vx(const chute::mpi::DomainSimulation& sim) { return sim.summary().mean_velocity_x; }

int time_from_file(const Options& o) {
  int rank = 0, ranks = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &ranks);
  chute::EngineParameters engine;  // the paper's, as chute-lammps-peer's
  engine.contact.law = chute::parse_contact_law(o.law);
  engine.contact.mu = o.mu;
  chute_io::LammpsData data = chute_io::read_lammps_data(o.data_path);
  const chute::Simulation built(std::move(data.particles), data.box, engine, o.tilt_deg);
  const chute::mpi::DomainGrid grid = o.domains.empty()
                                          ? chute::mpi::DomainGrid::for_ranks(built.box(), ranks)
                                          : chute::mpi::DomainGrid::parse(built.box(), o.domains);
  chute::mpi::DomainSimulation sim(MPI_COMM_WORLD, built.state(), grid);
  const std::size_t mobile = built.particles().mobile_count();
  const double vx_start = mean_vx(sim);
  const std::int64_t builds_start = sim.exchanged().rebuilds;
  MPI_Barrier(MPI_COMM_WORLD);
  const auto start = std::chrono::steady_clock::now();
  const std::int64_t chunk = o.trace_every > 0 ? o.trace_every : o.steps;
  const chute::mpi::ExchangeCount before = sim.exchanged();
  double ghosts = 0.0;
  for (std::int64_t done = 0; done < o.steps;) {
    const std::int64_t n = std::min(chunk, o.steps - done);
    sim.run(n);
    done += n;
    ghosts += static_cast<double>(sim.ghost_count());
    if (o.trace_every > 0) {
      const double vx = mean_vx(sim);
      if (rank == 0) std::printf("trace step=%lld mean_vx=%.15g\n", static_cast<long long>(done), vx);
    }
  }
  MPI_Barrier(MPI_COMM_WORLD);
  const std::chrono::duration<double> elapsed = std::chrono::steady_clock::now() - start;
  const chute::mpi::ExchangeCount& after = sim.exchanged();
  const auto chunks = static_cast<double>((o.steps + chunk - 1) / chunk);
  // Sums over the ranks: bytes, ghosts; the communication fraction is the mean of the ranks'.
  double figures[4] = {static_cast<double>(after.ghost_update_bytes - before.ghost_update_bytes),
                       static_cast<double>(after.rebuild_bytes - before.rebuild_bytes), ghosts / chunks,
                       (after.communication_seconds - before.communication_seconds) /
                           std::max(1e-12, after.step_seconds - before.step_seconds)};
  MPI_Allreduce(MPI_IN_PLACE, figures, 4, MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD);
  const double vx_end = mean_vx(sim);
  if (rank == 0) {
    const auto steps = static_cast<double>(o.steps);
    std::printf(
        "chute particle_steps_per_s=%.6g seconds=%.6g steps=%lld particles=%zu mean_vx=%.15g "
        "mean_vx_start=%.15g list_builds=%lld ranks=%d domains=%dx%d ghosts_per_rank=%.0f "
        "ghost_bytes_per_step=%.0f rebuild_bytes_per_step=%.0f communication_fraction=%.4f\n",
        static_cast<double>(mobile) * steps / elapsed.count(), elapsed.count(),
        static_cast<long long>(o.steps), mobile, vx_end, vx_start,
        static_cast<long long>(after.rebuilds - builds_start), ranks, grid.count_x(), grid.count_y(),
        figures[2] / ranks, figures[0] / steps, figures[1] / steps, figures[3] / ranks);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Times our engine shared among MPI ranks from a LAMMPS data file (run it under mpirun)"};
  Options o;
  app.add_option("--data", o.data_path, "LAMMPS data file to time from (chute-lammps-peer's)")
      ->capture_default_str();
  app.add_option("--theta", o.tilt_deg, "tilt [degrees]")->capture_default_str();
  add_model_options(app, o);
  app.add_option("--domains", o.domains, "the grid of domains KxM (default: the one cutting the least)");
  CLI11_PARSE(app, argc, argv);
  MPI_Init(&argc, &argv);
  int code = 0;
  try {
    code = time_from_file(o);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "chute-mpi-peer: %s\n", e.what());
    MPI_Abort(MPI_COMM_WORLD, 1);
  }
  MPI_Finalize();
  return code;
}
