#pragma once
// Bulk numbers of a pile at one instant: what a driver prints and what the
// quick physics checks read. Depth-resolved measurements live elsewhere.
#include "chute/simulation.hpp"

namespace chute {

struct PileSummary {
  std::size_t mobile_count = 0;
  double kinetic_energy_per_particle = 0.0;  // translational + rotational [m g d]
  double mean_velocity_x = 0.0;              // [sqrt(g d)]
  double base_surface = 0.0;                 // z of the base's surface
  // Pile height above the base surface, as twice the mean height of the
  // mobile centres above it: exact for a slab of uniform density, and
  // independent of a few particles thrown above the free surface.
  double height = 0.0;
  double max_overlap_ratio = 0.0;
  std::size_t contact_count = 0;
};

PileSummary summarize(const Simulation& sim);

}  // namespace chute
