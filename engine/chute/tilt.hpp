#pragma once
// The tilt angles the engine integrates with, checked in one place for the
// scene, the running simulation and the server's check of a request.
#include <cmath>
#include <numbers>
#include <optional>
#include <string>

#include "chute/errors.hpp"
#include "chute/vec3.hpp"

namespace chute {

// Why `tilt_deg` cannot be a tilt (outside [0, 90) degrees, or not a
// number); nothing when it can.
inline std::optional<std::string> tilt_problem(double tilt_deg) {
  if (tilt_deg >= 0.0 && tilt_deg < 90.0) return std::nullopt;
  return "tilt must be in [0, 90) degrees, got " + format_number(tilt_deg);
}

// Throws InputError naming `field` when `tilt_deg` cannot be a tilt.
inline void require_tilt(double tilt_deg, const char* field = "tilt_deg") {
  if (const auto problem = tilt_problem(tilt_deg)) throw InputError(field, *problem);
}

// Gravity g (sin theta, 0, -cos theta) on a chute tilted by `tilt_deg`.
inline Vec3 gravity_vector(double g, double tilt_deg) {
  const double theta = tilt_deg * std::numbers::pi / 180.0;
  return g * Vec3(std::sin(theta), 0.0, -std::cos(theta));
}

}  // namespace chute
