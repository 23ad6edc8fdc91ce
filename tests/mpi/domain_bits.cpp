// The same bits on any number of MPI ranks: a flowing chute advanced by
// chute::mpi::DomainSimulation on this run's ranks against the same chute
// advanced by chute::Simulation on one process (each rank runs that
// reference too), particle by particle, after a flow at one tilt, a tilt
// change, a ramp, a depth profile from samples gathered from the ranks, and a checkpoint gathered from these
// ranks and restarted on fewer of them; then a particle sent far above the pile, which one rank's cell grid
// refuses: every rank must refuse the step, none wait. Run under mpirun with any number of ranks and
// OMP_NUM_THREADS; `--domains KxM` picks the grid (default: for_ranks), `--n N --lx L --law linear --mu MU
// --base sparse --base-diameter D --accuracy A` another chute. Prints what it compared and exits 1 on the
// first phase that differs.
#include <mpi.h>
#include <omp.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "chute/accuracy.hpp"
#include "chute/depth_profile.hpp"
#include "chute/errors.hpp"
#include "chute/pile_summary.hpp"
#include "chute/scene.hpp"
#include "chute_mpi/domain_simulation.hpp"
#include "test_util.hpp"

namespace {

using chute::mpi::DomainGrid;
using chute::mpi::DomainSimulation;

using chute::testing::same_bits;

// Every particle of the shared run against the reference, on its owner;
// true on every rank when all agree and each was compared once.
bool compare(MPI_Comm comm, const DomainSimulation& shared, const chute::Simulation& alone,
             const char* phase) {
  const chute::Particles& local = shared.local_particles();
  const chute::Particles& ref = alone.particles();
  const std::vector<std::size_t> ref_index = ref.index_by_id();
  long counts[2] = {0, 0};  // compared, differing
  for (std::size_t i = local.fixed_count; i < local.fixed_count + shared.own_mobile_count(); ++i) {
    const std::size_t j = ref_index[static_cast<std::size_t>(shared.run_id(i))];
    ++counts[0];
    const bool same = same_bits(local.position[i], ref.position[j]) &&
                      same_bits(local.velocity[i], ref.velocity[j]) &&
                      same_bits(local.angular_velocity[i], ref.angular_velocity[j]) &&
                      same_bits(local.force[i], ref.force[j]) && same_bits(local.torque[i], ref.torque[j]);
    if (!same && counts[1]++ == 0)
      std::fprintf(stderr, "rank %d, %s: particle %d differs (x %.17g against %.17g)\n", shared.rank(), phase,
                   shared.run_id(i), local.position[i].x(), ref.position[j].x());
  }
  MPI_Allreduce(MPI_IN_PLACE, counts, 2, MPI_LONG, MPI_SUM, comm);
  const chute::Energies a = shared.energies(), b = alone.energies();
  const bool energies_same = same_bits(a.kinetic_translational, b.kinetic_translational) &&
                             same_bits(a.kinetic_rotational, b.kinetic_rotational) &&
                             same_bits(a.gravitational, b.gravitational) && same_bits(a.elastic, b.elastic);
  const bool ok = counts[1] == 0 && counts[0] == static_cast<long>(ref.mobile_count()) && energies_same;
  if (shared.rank() == 0)
    std::printf("%-28s step %6lld: %ld of %zu particles compared, %ld differ; energies %s (KE %.6g)\n", phase,
                static_cast<long long>(alone.step_count()), counts[0], ref.mobile_count(), counts[1],
                energies_same ? "the same bits" : "DIFFER", b.kinetic_translational);
  return ok;
}

bool same_state(const chute::SimulationState& a, const chute::SimulationState& b) {
  if (!chute::testing::difference_by_id(a.particles, b.particles).empty()) return false;
  if (a.contacts.size() != b.contacts.size() || a.step != b.step || !same_bits(a.tilt_deg, b.tilt_deg))
    return false;
  for (std::size_t k = 0; k < a.contacts.size(); ++k)
    if (a.contacts[k].id_first != b.contacts[k].id_first ||
        a.contacts[k].id_second != b.contacts[k].id_second ||
        !same_bits(a.contacts[k].tangential_displacement, b.contacts[k].tangential_displacement))
      return false;
  return true;
}

// A depth profile frame of a few steps from the shared run's samples
// (gathered on rank 0) against one from the reference's; true on every rank
// when every value of every bin has the same bits.
bool same_profile(MPI_Comm comm, DomainSimulation& shared, chute::Simulation& alone) {
  const chute::ProfileSpec spec{.bin_width = 0.37, .window = 3, .every = 1};
  const double height = chute::summarize(alone).height;
  chute::DepthProfiler from_ranks(spec, height, shared.box().area());
  chute::DepthProfiler from_one(spec, alone);
  for (int k = 0; k < 3; ++k) {
    shared.step();
    alone.step();
    from_ranks.sample(shared.pile_sample(0));
    from_one.sample(alone);
  }
  int same = 1;
  if (shared.rank() == 0) {
    const chute::ProfileFrame a = from_ranks.take_frame(), b = from_one.take_frame();
    std::vector<std::pair<const std::vector<double>*, const std::vector<double>*>> columns = {
        {&a.volume_fraction, &b.volume_fraction},
        {&a.velocity_x, &b.velocity_x},
        {&a.spin_y, &b.spin_y},
        {&a.temperature, &b.temperature},
        {&a.strain_rate, &b.strain_rate}};
    for (int c = 0; c < chute::kStressComponents; ++c) {
      columns.push_back({&a.stress_kinetic[c], &b.stress_kinetic[c]});
      columns.push_back({&a.stress_contact[c], &b.stress_contact[c]});
    }
    same = a.bins() == b.bins() && a.start_step == b.start_step && a.samples == b.samples ? 1 : 0;
    for (const auto& [x, y] : columns)
      for (std::size_t bin = 0; same && bin < x->size(); ++bin)
        same = same_bits((*x)[bin], (*y)[bin]) ? 1 : 0;
    std::printf("a depth profile frame of %zu bins from %d ranks' samples: %s\n", a.bins(), shared.ranks(),
                same ? "the same bits" : "DIFFERS");
  }
  MPI_Bcast(&same, 1, MPI_INT, 0, comm);
  return same != 0;
}

int fail(MPI_Comm comm, const char* why) {
  int rank = 0;
  MPI_Comm_rank(comm, &rank);
  if (rank == 0) std::printf("FAILED: %s\n", why);
  MPI_Finalize();
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  MPI_Comm world = MPI_COMM_WORLD;
  int rank = 0, ranks = 1;
  MPI_Comm_rank(world, &rank);
  MPI_Comm_size(world, &ranks);
  std::string domains;
  chute::SceneSpec spec;
  spec.length_x = 16.0;
  spec.length_y = 10.0;
  spec.pile_count = 2500;
  spec.tilt_deg = 28.0;
  spec.polydispersity = 0.05;
  chute::Accuracy accuracy = chute::Accuracy::fast;
  for (int a = 1; a + 1 < argc; a += 2) {
    const std::string key = argv[a], value = argv[a + 1];
    if (key == "--domains")
      domains = value;
    else if (key == "--n")
      spec.pile_count = std::stoll(value);
    else if (key == "--lx")
      spec.length_x = std::stod(value);
    else if (key == "--law")
      spec.engine.contact.law = chute::parse_contact_law(value);
    else if (key == "--mu")
      spec.engine.contact.mu = std::stod(value);
    else if (key == "--base")
      spec.base = chute::parse_base_kind(value);
    else if (key == "--base-diameter")
      spec.base_diameter = std::stod(value);
    else if (key == "--accuracy")
      accuracy = chute::parse_accuracy(value);
    else
      return fail(world, ("unknown option " + key).c_str());
  }
  spec.engine = chute::with_accuracy(spec.engine, accuracy);
  // By default test_threads' chute: above kParallelMinimum, polydisperse (a
  // constants row per pair), frictional (histories to carry), at `fast` (the
  // largest steps, the most migration per step).
  chute::Simulation alone = chute::build_scene(spec);
  alone.run(2000);  // flowing
  const DomainGrid grid =
      domains.empty() ? DomainGrid::for_ranks(alone.box(), ranks) : DomainGrid::parse(alone.box(), domains);
  DomainSimulation shared(world, alone.state(), grid);
  if (rank == 0)
    std::printf("%d ranks as %dx%d domains, %d threads each: N = %zu at %g deg, dt = %g\n", ranks,
                grid.count_x(), grid.count_y(), omp_get_max_threads(), alone.particles().mobile_count(),
                alone.tilt_deg(), alone.parameters().time_step);
  if (!compare(world, shared, alone, "from the state")) return fail(world, "the start differs");
  {
    // What admission counts for a rank (DomainGrid::held_region, its own and
    // its ghosts) against what each rank holds, within 5 % for the pile's
    // unevenness: it fails if a rank held ghosts beyond the halo.
    double largest = 0.0;
    for (double d : alone.particles().diameter) largest = std::max(largest, d);
    const chute::PeriodicBox held = grid.held_region(largest + alone.parameters().skin);
    const double expected = held.area() / alone.box().area() * static_cast<double>(alone.particles().size());
    long most = static_cast<long>(shared.local_particles().size());
    MPI_Allreduce(MPI_IN_PLACE, &most, 1, MPI_LONG, MPI_MAX, world);
    if (rank == 0)
      std::printf("particles held by one rank: at most %ld, admission's estimate %.0f\n", most, expected);
    if (static_cast<double>(most) > 1.05 * expected)
      return fail(world, "a rank holds more than admission counts");
  }
  alone.run(800);
  shared.run(800);
  if (!compare(world, shared, alone, "flowing at 28 deg")) return fail(world, "the flow differs");
  alone.set_tilt_deg(22.0);
  shared.set_tilt_deg(22.0);
  alone.run(600);
  shared.run(600);
  if (!compare(world, shared, alone, "after a change to 22 deg"))
    return fail(world, "the tilt change differs");
  for (int k = 1; k <= 30; ++k) {
    alone.set_tilt_deg(22.0 + 0.1 * k);
    shared.set_tilt_deg(22.0 + 0.1 * k);
    alone.run(20);
    shared.run(20);
  }
  if (!compare(world, shared, alone, "after a ramp to 25 deg")) return fail(world, "the ramp differs");
  if (!same_profile(world, shared, alone)) return fail(world, "the depth profile differs");
  long moved[2] = {static_cast<long>(shared.exchanged().rebuilds),
                   static_cast<long>(shared.exchanged().migrants)};
  MPI_Allreduce(MPI_IN_PLACE, moved, 2, MPI_LONG, MPI_SUM, world);
  if (rank == 0) std::printf("rebuilds %ld (all ranks), migrants %ld\n", moved[0] / ranks, moved[1]);
  if (moved[0] < 3L * ranks) return fail(world, "fewer than 3 list rebuilds: the test did not exercise them");
  if (ranks > 1 && moved[1] == 0) return fail(world, "no particle migrated: the test did not exercise it");

  // A checkpoint gathered from these ranks is the one-process state, and
  // restarts on fewer ranks (one rank fewer, at least one) with the same bits.
  const chute::SimulationState saved = shared.state();
  const chute::SimulationState expected = alone.state();
  int state_same = same_state(saved, expected) ? 1 : 0;
  MPI_Allreduce(MPI_IN_PLACE, &state_same, 1, MPI_INT, MPI_MIN, world);
  if (rank == 0)
    std::printf("state gathered from %d ranks: %s\n", ranks,
                state_same ? "the one-process state" : "DIFFERS");
  if (!state_same) return fail(world, "the gathered state differs");
  const int fewer = ranks > 1 ? ranks - 1 : 1;
  MPI_Comm part = MPI_COMM_NULL;
  MPI_Comm_split(world, rank < fewer ? 0 : MPI_UNDEFINED, rank, &part);
  int ok = 1;
  if (part != MPI_COMM_NULL) {
    DomainSimulation resumed(part, saved, DomainGrid::for_ranks(saved.box, fewer));
    alone.run(600);
    resumed.run(600);
    char phase[64];
    std::snprintf(phase, sizeof phase, "restarted on %d rank(s)", fewer);
    ok = compare(part, resumed, alone, phase) ? 1 : 0;
    MPI_Comm_free(&part);
  }
  MPI_Allreduce(MPI_IN_PLACE, &ok, 1, MPI_INT, MPI_MIN, world);
  if (!ok) return fail(world, "the restart differs");

  // A particle sent far above the pile: the rank that holds it cannot grid
  // it at the next rebuild (as one process cannot), and every rank refuses.
  chute::SimulationState wild = saved;  // the same on every rank (alone went on on fewer)
  // 1e8 d up in one step: far beyond any cell grid (2^20 cells), short of the 1e9 d the drift refuses.
  wild.particles.velocity[wild.particles.fixed_count].z() = 1e8 / wild.parameters.time_step;
  DomainSimulation far(world, wild, grid);
  int refused = 0;
  try {
    far.step();
  } catch (const chute::InputError& e) {
    refused = 1;
    std::printf("rank %d refused: %s\n", rank, e.what());
  } catch (const chute::mpi::PeerFailure&) {
    refused = 1;
  }
  MPI_Allreduce(MPI_IN_PLACE, &refused, 1, MPI_INT, MPI_MIN, world);
  // Ranks given different states are told so, every one of them.
  chute::SimulationState mine = saved;
  mine.particles.position[mine.particles.fixed_count].x() += rank == 0 ? 1e-9 : 0.0;
  int told = 0;
  try {
    DomainSimulation mixed(world, mine, grid);
  } catch (const chute::InputError& e) {
    told = std::string(e.what()).find("different states") != std::string::npos ? 1 : 0;
  }
  MPI_Allreduce(MPI_IN_PLACE, &told, 1, MPI_INT, MPI_MIN, world);
  if (ranks > 1 && !told) return fail(world, "ranks given different states were not told so");
  if (!refused) return fail(world, "a particle far above the pile was not refused on every rank");
  if (rank == 0) std::printf("a particle far above the pile: refused on every rank\n");
  if (rank == 0) std::printf("the same bits on %d ranks\n", ranks);
  MPI_Finalize();
  return 0;
}
