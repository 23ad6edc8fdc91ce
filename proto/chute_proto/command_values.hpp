#pragma once
// The values of a command that the schema cannot constrain, checked by one
// rule in the server (request_check.cpp) and in the clients that check
// before sending (a protocol file is refused at its line, before it runs
// for hours). The tilt's range is the engine's own (chute/tilt.hpp).
#include <cmath>

namespace chute::proto {

// SetTilt.ramp_rate_deg_per_tau: a ramp's rate is a positive, finite number.
inline constexpr const char* kRampRateRule = "must be a positive rate in deg/tau";
inline bool is_ramp_rate(double deg_per_tau) { return std::isfinite(deg_per_tau) && deg_per_tau > 0.0; }

}  // namespace chute::proto
