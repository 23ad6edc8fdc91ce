#pragma once
// The simulation box: periodic in x and y with lengths L_x, L_y; open in z.
#include <cmath>
#include <cstdint>

#include "chute/vec3.hpp"

namespace chute {

// The largest box side and base area a scene or a state may have [d, d^2]:
// a slab base alone is ~3 fixed spheres per d^2.
inline constexpr double kMaxBoxLength = 1e4;
inline constexpr double kMaxBaseArea = 1e6;

struct PeriodicBox {
  double length_x = 20.0;
  double length_y = 10.0;

  double area() const { return length_x * length_y; }

  // r_i - r_j under the minimum-image convention. rint is odd-symmetric, so
  // the separation of (j, i) is exactly the negation of that of (i, j).
  Vec3 separation(const Vec3& ri, const Vec3& rj) const {
    Vec3 d = ri - rj;
    d.x() -= length_x * std::rint(d.x() / length_x);
    d.y() -= length_y * std::rint(d.y() / length_y);
    return d;
  }

  // The same for positions already wrapped into [0, L): one conditional
  // correction per axis instead of a division and a rounding. Also exactly
  // antisymmetric in (ri, rj).
  Vec3 wrapped_separation(const Vec3& ri, const Vec3& rj) const {
    Vec3 d = ri - rj;
    d.x() = nearest_image(d.x(), length_x);
    d.y() = nearest_image(d.y(), length_y);
    return d;
  }

  // One coordinate of that: d in (-L, L) mapped into [-L/2, L/2]. A
  // selection, not a branch, so that the vectorised contact loop can use it.
  static double nearest_image(double d, double length) {
    return d > 0.5 * length ? d - length : d < -0.5 * length ? d + length : d;
  }

  // Maps a position back into [0, L) in x and y, counting the images crossed.
  void wrap(Vec3& r, std::int32_t& image_x, std::int32_t& image_y) const {
    wrap_coordinate(r.x(), length_x, image_x);
    wrap_coordinate(r.y(), length_y, image_y);
  }

 private:
  static void wrap_coordinate(double& x, double length, std::int32_t& image) {
    if (x >= 0.0 && x < length) return;
    const double shift = std::floor(x / length);
    x -= length * shift;
    image += static_cast<std::int32_t>(shift);
    // x - L floor(x/L) can round up to exactly L for a tiny negative x.
    if (x >= length) {
      x -= length;
      image += 1;
    }
  }
};

}  // namespace chute
