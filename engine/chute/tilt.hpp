#pragma once
// The tilt angles the engine integrates with, checked in one place for the
// scene, the running simulation and the server's check of a request.
#include <optional>
#include <string>

#include "chute/errors.hpp"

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

}  // namespace chute
