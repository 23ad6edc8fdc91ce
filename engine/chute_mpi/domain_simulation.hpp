#pragma once
// One chute run shared among the ranks of an MPI communicator by domains
// in x and y (domain_grid.hpp), with the same bits as chute::Simulation on
// one process, for any number of ranks and threads:
// - each rank holds the particles of its domain (its own) and copies of
//   every particle closer than the halo (the largest diameter plus the
//   skin) to it (ghosts), renewed from their owners after every drift;
// - it evaluates every listed pair among them with the engine's own loop
//   (contact_forces.hpp): a pair's arithmetic depends on its two particles
//   alone, oriented by id, so a pair that two ranks hold comes out the same
//   on both, and a pair one of whose particles a rank owns is listed there;
// - each own particle sums its contacts in the order of its partners' ids,
//   as on one process: the local ids number a rank's particles in the
//   order of their ids in the run, so every order the engine takes from
//   ids is the run's;
// - the list is rebuilt when the one-process rule says so (list_validity:
//   its layer boxes joined over the ranks); at a rebuild particles migrate
//   to the rank of their domain, and every contact history goes from the
//   ranks that own one of its particles to every rank that holds one;
// - the energies and the state are gathered and summed in id order.
// Every member function but the getters is collective: every rank of the
// communicator calls it, in the same order.
#include <mpi.h>

#include <array>
#include <cstdint>
#include <vector>

#include "chute/cell_grid.hpp"
#include "chute/contact_forces.hpp"
#include "chute/list_validity.hpp"
#include "chute/neighbour_list.hpp"
#include "chute/pile_sample.hpp"
#include "chute/pile_summary.hpp"
#include "chute/simulation.hpp"
#include "chute_mpi/domain_grid.hpp"
#include "chute_mpi/peer_failure.hpp"
#include "chute_mpi/records.hpp"

namespace chute::mpi {

// What a rank sent since the construction (for the benchmark's table).
struct ExchangeCount {
  std::int64_t ghost_update_bytes = 0;  // positions and velocities after each drift
  std::int64_t rebuild_bytes = 0;       // migrants, new ghosts, histories at the rebuilds
  std::int64_t rebuilds = 0;
  std::int64_t migrants = 0;  // particles that arrived from another rank at a rebuild
  // Wall time of the steps, and the part of it spent in MPI calls (moving
  // data, and waiting there for the other ranks).
  double step_seconds = 0.0;
  double communication_seconds = 0.0;
};

class DomainSimulation {
 public:
  // Every rank passes the same state (a scene built, or a checkpoint read,
  // on each); it is validated as Simulation::restore validates it, and the
  // run goes on from it as a restored Simulation would, bit for bit.
  // `grid` must have as many domains as `comm` has ranks (InputError
  // "ranks" otherwise).
  DomainSimulation(MPI_Comm comm, const SimulationState& state, const DomainGrid& grid);

  void step();
  void run(std::int64_t steps);
  void set_tilt_deg(double tilt_deg);
  double tilt_deg() const { return tilt_deg_; }
  std::int64_t step_count() const { return step_; }
  double time() const { return static_cast<double>(step_) * parameters_.time_step; }
  const EngineParameters& parameters() const { return parameters_; }
  const PeriodicBox& box() const { return box_; }

  // The same bits as Simulation::energies and chute::summarize of the run
  // on one process.
  Energies energies() const;
  PileSummary summary() const;
  double base_surface() const { return base_surface_; }
  std::size_t fixed_count() const { return base_.size(); }
  // The whole state on every rank (`root` < 0), or on rank `root` alone (the
  // others get an empty one): fixed spheres first, then the mobile ones by
  // id; contacts sorted by ids. Restored on any number of ranks (or by
  // Simulation::restore) it goes on with the same bits.
  SimulationState state(int root = -1) const;
  // What a depth profile reads (pile_sample.hpp), gathered on rank `root`
  // (the others get an empty one): what DepthProfiler::sample reads of the
  // run on one process, with the same bits, but for the storage order,
  // which is by id.
  PileSample pile_sample(int root = 0) const;

  // This rank's view: its own mobile particles (storage [fixed, fixed +
  // own)), the ghosts after them, the particles' ids in the run.
  const Particles& local_particles() const { return local_; }
  std::size_t own_mobile_count() const { return own_end_ - local_.fixed_count; }
  std::size_t ghost_count() const { return local_.size() - own_end_; }
  std::int32_t run_id(std::size_t i) const { return run_id_[static_cast<std::size_t>(local_.id[i])]; }
  const ExchangeCount& exchanged() const { return exchanged_; }
  int rank() const { return rank_; }
  int ranks() const { return ranks_; }
  const DomainGrid& grid() const { return grid_; }

 private:
  // Sets this rank's particles from its own mobile ones, its ghosts and the
  // histories of pairs (by run ids, any order, repeats allowed), then
  // orders them, lists their pairs and takes the validity's reference.
  void assemble(const std::vector<ParticleRecord>& own, const std::vector<ParticleRecord>& ghosts,
                std::vector<HistoryRecord> histories);
  // Migrants, ghosts and histories moved for a rebuild, then assemble.
  void redistribute();
  void update_ghosts();
  // Every own mobile particle of every rank, by run id, on rank `root` (< 0: on every rank).
  std::vector<ParticleRecord> gather_mobile(int root) const;
  // The run's particles: the base, then `mobile` (by id), under their run ids.
  Particles run_particles(const std::vector<ParticleRecord>& mobile) const;
  bool rebuild_due();
  void evaluate_contacts(double history_dt);
  // The sums over the run's mobile particles in id order of K terms that
  // `terms(i, out)` writes for own particle i, as sum_mobile_by_id adds them.
  template <std::size_t K, class Terms>
  std::array<double, K> sum_mobile_by_id(Terms terms) const;

  MPI_Comm comm_;
  int rank_ = 0;
  int ranks_ = 1;
  DomainGrid grid_;
  PeriodicBox box_;
  EngineParameters parameters_;
  double tilt_deg_ = 0.0;
  Vec3 gravity_ = Vec3(0.0, 0.0, -1.0);
  std::int64_t step_ = 0;
  std::size_t run_particle_count_ = 0;
  double contact_reach_ = 0.0;  // the largest diameter of the run
  double halo_ = 0.0;           // contact_reach_ + skin

  std::vector<ParticleRecord> base_;  // every fixed sphere of the run (they never move)
  Particles local_;                   // ids are local ids
  std::size_t own_end_ = 0;           // own mobile particles are [fixed_count, own_end_)
  std::vector<std::int32_t> run_id_;  // run id of each local id
  std::vector<char> owns_;            // storage order: this rank's domain holds it (fixed ones too)
  std::vector<double> inverse_mass_;
  std::vector<double> inverse_inertia_;
  NeighbourList list_;
  ListValidity validity_;
  CellGrid sort_grid_;
  ContactSummary summary_;
  double base_surface_ = 0.0;
  double largest_overlap_ratio_ = 0.0;  // over every rank, at the last evaluation
  // Per peer rank: the own particles whose ghost it holds, and the ghosts
  // this rank holds of its particles, both by run id (storage indices).
  std::vector<int> send_peers_, receive_peers_;
  std::vector<std::vector<std::uint32_t>> send_index_, receive_index_;
  std::vector<std::vector<GhostUpdate>> send_buffer_, receive_buffer_;
  ExchangeCount exchanged_;
};

}  // namespace chute::mpi
