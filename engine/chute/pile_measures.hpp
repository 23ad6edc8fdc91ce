#pragma once
// Bulk numbers of a pile from one depth-profile frame: the height, the bulk
// volume fraction, the surface and depth-averaged velocities and the Froude
// number Fr = v / sqrt(g h) of the paper's eq. (9).
//
// These are the project's definitions of these measures (docs/measures.md);
// the analysis package (python/chute/analysis/measures.py) holds the same, and
// tests/data/measures.toml pins both to the same answers.
#include <cstddef>

#include "chute/depth_profile.hpp"

namespace chute {

// The bulk: the bins whose centres lie between these fractions of the height.
inline constexpr double kBulkLow = 0.25;
inline constexpr double kBulkHigh = 0.75;
// The surface layer: the bins whose centres lie in [h - kSurfaceDepth, h] [d].
inline constexpr double kSurfaceDepth = 2.0;

struct PileMeasures {
  // Mean phi over the bulk bins (two passes: a first height from phi_max / 2,
  // then the bulk inside it).
  double bulk_volume_fraction = 0.0;
  // The profile height: where phi falls to half of phi_bulk above the base
  // surface (linear interpolation between bins, searched from the top down).
  // The trace's height (pile_summary.hpp) is the other definition, from the
  // particles' mean height.
  double height = 0.0;
  // h = pi N d^3 / (6 A phi_bulk), the paper's h_0 with the measured phi.
  double height_from_count = 0.0;
  // surface_velocity(frame, height): the paper's v at the top.
  double surface_velocity = 0.0;
  // depth_averaged_velocity(frame).
  double depth_averaged_velocity = 0.0;
  double froude_number = 0.0;  // surface_velocity / sqrt(g height)
};

// The profile height as above, taking the bulk from `bulk_volume_fraction`;
// 0 when phi never falls through half of it.
double profile_height(const ProfileFrame& frame, double bulk_volume_fraction);
// Mean phi over the bins with centres in [kBulkLow h, kBulkHigh h]; 0 if none.
double bulk_volume_fraction(const ProfileFrame& frame, double height);
// v_x weighted by phi over the bins with centres in [h - kSurfaceDepth, h]
// (empty bins have no weight); 0 if they hold no particles.
double surface_velocity(const ProfileFrame& frame, double height);
// sum phi v_x / sum phi over every bin: the mass-weighted mean of the pile
// (for equal spheres the trace's mean v_x of the particles, up to binning).
double depth_averaged_velocity(const ProfileFrame& frame);

// `particle_volume` is the total volume of the mobile particles (N pi d^3 / 6
// for equal spheres), `area` the base area, `gravity` |g|.
PileMeasures measure_pile(const ProfileFrame& frame, double particle_volume, double area, double gravity);

}  // namespace chute
