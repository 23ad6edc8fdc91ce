#pragma once
// A chute: particles on a fixed rough base in a box periodic in x and y,
// under gravity g (sin theta, 0, -cos theta), advanced by velocity Verlet.
//
// One step (dt):  v += dt/2 (F/m + g);  w += dt/2 T/I;  r += dt v;
//                 rebuild the neighbour list if needed;  F, T = contacts(r, v, w);
//                 v += dt/2 (F/m + g);  w += dt/2 T/I.
// The contact forces use the half-step velocities, as in LAMMPS. Gravity is
// applied in the kicks, so a tilt set between two steps acts from the next
// step on, exactly.
#include <cstdint>
#include <vector>

#include "chute/box.hpp"
#include "chute/contact_forces.hpp"
#include "chute/list_validity.hpp"
#include "chute/neighbour_list.hpp"
#include "chute/parameters.hpp"
#include "chute/particles.hpp"
#include "chute/step_account.hpp"
#include "chute/work_split.hpp"

namespace chute {

struct Energies {
  double kinetic_translational = 0.0;
  double kinetic_rotational = 0.0;
  double gravitational = 0.0;  // m (z cos theta - x sin theta), x unwrapped
  double elastic = 0.0;        // the contact law's normal and tangential spring energies
  double total() const { return kinetic_translational + kinetic_rotational + gravitational + elastic; }
};

// Everything the next step reads. Restoring it continues the trajectory bit
// for bit, whatever happened in between (checkpoints, restarts).
struct SimulationState {
  Particles particles;  // forces and torques included: they are from the last step
  PeriodicBox box;
  EngineParameters parameters;
  double tilt_deg = 0.0;
  std::int64_t step = 0;
  std::vector<ContactHistory> contacts;  // sorted by (id_first, id_second)
};

class Simulation {
 public:
  // Validates the parameters and the geometry (InputError names the field),
  // and evaluates the forces of step 0. `contacts` are histories to start
  // from (by particle id); this evaluation adds no tangential displacement
  // (dt = 0) but projects and truncates them as every step does.
  Simulation(Particles particles, PeriodicBox box, EngineParameters parameters, double tilt_deg,
             const std::vector<ContactHistory>& contacts = {});

  // The state to save, and a simulation that continues from a saved one
  // (validated like a new one; the forces are taken as saved, not evaluated).
  SimulationState state() const;
  static Simulation restore(SimulationState state);

  void step();
  void run(std::int64_t steps);

  // The tilt of the chute in degrees, in [0, 90). Takes effect from the next step.
  void set_tilt_deg(double tilt_deg);
  double tilt_deg() const { return tilt_deg_; }
  Vec3 gravity() const { return gravity_; }

  std::int64_t step_count() const { return step_; }
  double time() const { return static_cast<double>(step_) * parameters_.time_step; }

  const Particles& particles() const { return particles_; }
  const PeriodicBox& box() const { return box_; }
  const EngineParameters& parameters() const { return parameters_; }
  const NeighbourList& neighbour_list() const { return list_; }
  const ContactSummary& last_contacts() const { return summary_; }
  // Where the steps' time went since the construction or the last reset
  // (not part of the state: a restored simulation starts a new account).
  const StepAccount& account() const { return account_; }
  void reset_account() { account_ = StepAccount{}; }

  Energies energies() const;
  // Height of the base's surface (rough_base.hpp), fixed for the run.
  double base_surface() const { return base_surface_; }
  // Contact histories keyed by particle ids (for checkpoints and tests).
  std::vector<ContactHistory> contacts() const { return list_.contacts(particles_); }

  // Memory held by particles, neighbour list, contact history and cell grids, in bytes.
  std::size_t memory_bytes() const;

 private:
  struct RestoreTag {};
  Simulation(SimulationState state, RestoreTag);
  void check_and_prepare(const std::vector<ContactHistory>& contacts);
  void rebuild_neighbours(const std::vector<ContactHistory>& saved);
  // The law over all pairs and the overlap check. `history_dt` advances the
  // tangential displacements (0 at construction).
  void evaluate_contacts(double history_dt);
  // evaluate_contacts and every particle's contact sum.
  void compute_forces(double history_dt);
  [[noreturn]] void report_insane_particle() const;

  Particles particles_;
  PeriodicBox box_;
  EngineParameters parameters_;
  NeighbourList list_;
  ListValidity validity_;  // when list_ must be rebuilt
  CellGrid sort_grid_;
  // 1/m and 1/I in storage order, renewed whenever the storage is reordered.
  std::vector<double> inverse_mass_;
  std::vector<double> inverse_inertia_;
  ContactSummary summary_;
  // The threads' parts of each pass, each sized by that pass's own timings:
  // a thread's particles may cost more in one pass than in another (the
  // base's contacts, the surface's few).
  WorkSplit drift_split_, pair_split_, sum_split_;
  StepAccount account_;
  double base_surface_ = 0.0;
  double tilt_deg_ = 0.0;
  Vec3 gravity_ = Vec3(0.0, 0.0, -1.0);
  std::int64_t step_ = 0;
};

}  // namespace chute
