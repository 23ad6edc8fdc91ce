#pragma once
// Particle state, one array per quantity. Fixed (base) particles occupy the
// index range [0, fixed_count) and mobile ones [fixed_count, size), so loops
// over mobile particles need no test. Storage order may change (spatial
// sorting); `id` is the particle's stable name and orders every force sum.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "chute/vec3.hpp"

namespace chute {

struct Particles {
  std::vector<Vec3> position;
  std::vector<Vec3> velocity;
  std::vector<Vec3> angular_velocity;
  std::vector<Vec3> force;
  std::vector<Vec3> torque;
  std::vector<double> diameter;
  std::vector<double> mass;
  std::vector<std::int32_t> id;
  // Periodic images crossed in x and y: the unwrapped position is
  // position + image * L (needed for the gravitational energy of a flow).
  std::vector<std::int32_t> image_x;
  std::vector<std::int32_t> image_y;
  std::size_t fixed_count = 0;

  std::size_t size() const { return position.size(); }
  std::size_t mobile_count() const { return size() - fixed_count; }
  bool is_fixed(std::size_t i) const { return i < fixed_count; }

  // Solid sphere: I = m d^2 / 10.
  double moment_of_inertia(std::size_t i) const { return 0.1 * mass[i] * diameter[i] * diameter[i]; }

  void reserve(std::size_t n);
  // Appends a particle; fixed ones go before all mobile ones.
  void add(const Vec3& r, const Vec3& v, const Vec3& omega, double d, double m, bool fixed,
           std::int32_t particle_id);
  // Reorders storage by `order` (new index k holds old particle order[k]).
  void permute(const std::vector<std::size_t>& order);
  // Storage index of each id (ids are dense in [0, size)). Measurements sum
  // in this order, so that their bits do not depend on the storage order,
  // which a restored run chooses afresh.
  std::vector<std::size_t> index_by_id() const;
};

// A particle this far away has left any physics the engine integrates
// (and its periodic image count would overflow).
inline constexpr double kFarAway = 1.0e9;
// Whether a particle at r moving at v and spinning at w is still within
// reach: finite and nearer than kFarAway.
inline bool within_reach(const Vec3& r, const Vec3& v, const Vec3& w) {
  return std::abs(r.x()) < kFarAway && std::abs(r.y()) < kFarAway && std::abs(r.z()) < kFarAway &&
         std::isfinite(v.sum() + w.sum());
}
// The same for particle i.
inline bool within_reach(const Particles& p, std::size_t i) {
  return within_reach(p.position[i], p.velocity[i], p.angular_velocity[i]);
}

// Below this many particles (or pairs) a loop runs on one thread: starting
// threads would cost more than the work. Threads never change results.
inline constexpr std::ptrdiff_t kParallelMinimum = 2000;

// Material density in units where a sphere of diameter 1 has mass 1.
inline constexpr double kParticleDensity = 6.0 / 3.14159265358979323846;
inline double sphere_mass(double d) { return d * d * d; }

}  // namespace chute
