#include "chute/memory_estimate.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "chute/neighbour_list.hpp"

namespace chute {

namespace {

constexpr double kPi = std::numbers::pi;
// Densest packing of equal disks in a plane, and the densest random packing
// of spheres: no base layer or pile can hold more.
constexpr double kHexagonalDiskFraction = 0.9069;
constexpr double kRandomCloseFraction = 0.64;
// Random sequential addition of disks saturates here.
constexpr double kSaturatedDiskFraction = 0.547;

// Per particle: 5 Vec3 + diameter + mass + id + 2 images (Particles, and so
// a checkpoint); in memory also 1/m and 1/I (Simulation), a cell index and a
// sorted entry in each of the two cell grids (the neighbour list's and the
// spatial sort's), and the position at the list's build and its layer
// (ListValidity), and the list search's copy in cell order (position, half
// diameter, entry).
constexpr double kStoredParticleBytes = 5 * 24 + 2 * 8 + 3 * 4;
constexpr double kParticleBytes = kStoredParticleBytes + 2 * 8 + 2 * (8 + 4) + 24 + 4 + 4 * 8 + 4;
// Per pair: both indices, the result row, two incidence entries and their
// copies in the pairs' order, and the per-block copy of the indices made
// while building;
// with friction a tangential history, with unlike particles a row of
// constants.
constexpr double kPairBytes = 2 * 4 + sizeof(PairResult) + 2 * 4 + 2 * 4 + 2 * 4;
constexpr double kHistoryBytes = sizeof(Vec3);
constexpr double kConstantsBytes = sizeof(PairConstants);

double disks_per_area(double fraction, double diameter) {
  return fraction / (kPi * diameter * diameter / 4.0);
}

// At most as many base spheres as the densest layers of the base kind hold.
double base_estimate(const SceneSpec& spec) {
  const double area = spec.length_x * spec.length_y;
  const double d_min = 1.0 - spec.polydispersity;  // the smallest a drawn diameter can be
  const double lambda = spec.base_diameter;
  switch (spec.base) {
    case BaseKind::monolayer:
      return area * disks_per_area(kHexagonalDiskFraction, lambda * d_min);
    case BaseKind::slab:
      return area * disks_per_area(kHexagonalDiskFraction, d_min) +
             area * spec.slab_thickness * kRandomCloseFraction / (kPi * d_min * d_min * d_min / 6.0);
    case BaseKind::sparse: {
      const double plate = area / (kPlateSphereDiameter * kPlateSphereDiameter);
      const double covered = spec.base_area_fraction > 0.0 ? spec.base_area_fraction : kSaturatedDiskFraction;
      return plate + area * disks_per_area(std::max(covered, kSaturatedDiskFraction), lambda * d_min);
    }
  }
  return 0.0;
}

}  // namespace

MemoryEstimate estimate_memory(const SceneSpec& spec, std::int64_t known_base_particles) {
  MemoryEstimate e;
  const double base =
      known_base_particles >= 0 ? static_cast<double>(known_base_particles) : base_estimate(spec);
  e.base_particles = static_cast<std::int64_t>(std::ceil(base));
  const double particles = static_cast<double>(spec.pile_count) + base;
  // Pairs are listed within the two radii plus the skin. A sphere among
  // equal ones has at most 12 touching neighbours (the kissing number), and
  // within a skin s about (1 + s)^3 times that: at most 6 (1 + s)^3 pairs
  // per pile sphere, counted once per pair (piles have 3 to 3.5: the
  // estimate errs on the safe side by about two). Base spheres are reached
  // only by pile spheres (fixed pairs are not listed): one more pair per
  // base sphere covers their share.
  const double shell = 1.0 + spec.engine.skin;
  const double per_sphere = 6.0 * shell * shell * shell;
  const double pairs = static_cast<double>(spec.pile_count) * per_sphere + base;
  e.pairs = static_cast<std::int64_t>(std::ceil(pairs));
  const bool friction = has_friction(spec.engine.contact);
  const bool unlike = spec.polydispersity > 0.0 || spec.base_diameter != 1.0 || spec.base == BaseKind::sparse;
  const double pair_bytes = kPairBytes + (friction ? kHistoryBytes : 0.0) + (unlike ? kConstantsBytes : 0.0);
  e.simulation_bytes = static_cast<std::int64_t>(std::ceil(particles * kParticleBytes + pairs * pair_bytes));
  // A checkpoint stores 5 Vec3, diameter, mass, id and images per particle,
  // and (id, id, Vec3) per contact history: at most one per pair; and the
  // file's own structure and the scene's description.
  constexpr double kFileOverhead = 64 * 1024;
  e.checkpoint_bytes = static_cast<std::int64_t>(std::ceil(
      kFileOverhead + particles * kStoredParticleBytes + (friction ? pairs * (2 * 4 + kHistoryBytes) : 0.0)));
  return e;
}

ProfileEstimate estimate_profile(const ProfileSpec& profile, const SceneSpec& scene) {
  ProfileEstimate e;
  double height = profile.height;
  if (height <= 0.0) {
    const double pile_height =
        static_cast<double>(scene.pile_count) * (kPi / 6.0) / (0.5 * scene.length_x * scene.length_y);
    height = 1.5 * pile_height + 5.0;
  }
  // Bins cover [-1 d, height) (depth_profile.cpp).
  e.bins = static_cast<std::int64_t>(std::ceil((height + 1.0) / profile.bin_width));
  // The window's sums (21 values per bin) and the frame (26 per bin).
  e.profiler_bytes = e.bins * (21 + 26) * 8;
  // 26 packed doubles per bin, and their fields' tags and lengths.
  e.frame_bytes = e.bins * 26 * 8 + 26 * 16 + 256;
  return e;
}

}  // namespace chute
