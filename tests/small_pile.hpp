#pragma once
// The small pile on a monolayer base that several suites build (energy
// conservation, LAMMPS data, the client's inspect, restart refusals): N
// spheres poured on a length_x x length_y monolayer, with the scene's
// defaults for the rest (the tilt too). A suite sets what else it needs.
#include <cstdint>

#include "chute/scene.hpp"

namespace chute::testing {

inline SceneSpec small_pile(std::int64_t count, double length_x, double length_y) {
  SceneSpec spec;
  spec.pile_count = count;
  spec.length_x = length_x;
  spec.length_y = length_y;
  spec.base = BaseKind::monolayer;
  return spec;
}

}  // namespace chute::testing
