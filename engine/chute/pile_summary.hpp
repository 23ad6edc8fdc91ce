#pragma once
// Bulk numbers of a pile at one instant: one sample of the energy traces,
// and what a driver prints. Depth-resolved measurements are in
// depth_profile.hpp, numbers derived from a profile in pile_measures.hpp.
#include <cstdint>

#include "chute/simulation.hpp"

namespace chute {

struct PileSummary {
  std::int64_t step = 0;
  double time = 0.0;
  std::size_t mobile_count = 0;
  // Energies per mobile particle [m g d].
  double kinetic_energy_per_particle = 0.0;  // translational + rotational
  double translational_energy_per_particle = 0.0;
  double rotational_energy_per_particle = 0.0;
  double potential_energy_per_particle = 0.0;  // m (z cos theta - x sin theta), x unwrapped
  double elastic_energy_per_particle = 0.0;
  double mean_velocity_x = 0.0;  // [sqrt(g d)]
  double base_surface = 0.0;     // z of the base's surface
  // Pile height above the base surface, as twice the mean height of the
  // mobile centres above it: exact for a slab of uniform density, cheap, and
  // independent of a few particles thrown above the free surface. The
  // profile-based height is in pile_measures.hpp.
  double height = 0.0;
  std::size_t contact_count = 0;
  double max_overlap_ratio = 0.0;  // largest delta / d of the last step
};

PileSummary summarize(const Simulation& sim);

// The per-particle numbers of a summary from its sums over the mobile
// particles (in id order): the energies, sum v_x and sum z. summarize uses
// it, and so does a run shared among processes (engine/chute_mpi), so that
// both give the same bits.
void set_from_sums(PileSummary& s, const Energies& e, double sum_velocity_x, double sum_z);

}  // namespace chute
