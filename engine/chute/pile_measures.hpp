#pragma once
// Bulk numbers of a pile from one depth-profile frame: the height, the bulk
// volume fraction, the surface and depth-averaged velocities and the Froude
// number Fr = v / sqrt(g h) of the paper's eq. (9).
#include <cstddef>

#include "chute/depth_profile.hpp"

namespace chute {

struct PileMeasures {
  // Mean phi over the bins between 25 % and 75 % of the height (two passes:
  // a first height from phi_max / 2, then the bulk inside it).
  double bulk_volume_fraction = 0.0;
  // Height above the base surface where phi falls to half of phi_bulk
  // (linear interpolation between bins, searched from the top down).
  double height = 0.0;
  // h = pi N d^3 / (6 A phi_bulk), the paper's h_0 with the measured phi.
  double height_from_count = 0.0;
  // Mean v_x of the bins within 1 d below `height`: the paper's v at the top.
  double surface_velocity = 0.0;
  // integral phi v_x dz / integral phi dz (mass-weighted mean of the pile).
  double depth_averaged_velocity = 0.0;
  double froude_number = 0.0;  // surface_velocity / sqrt(g height)
};

// `particle_volume` is the total volume of the mobile particles (N pi d^3 / 6
// for equal spheres), `area` the base area, `gravity` |g|.
PileMeasures measure_pile(const ProfileFrame& frame, double particle_volume, double area, double gravity);

}  // namespace chute
