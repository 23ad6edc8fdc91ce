#pragma once
// The two ways the engine refuses to go on: bad input, and an integration
// that has left the physics it was set up for. Both carry enough to act on.
#include <cstdint>
#include <cstdio>
#include <stdexcept>
#include <string>

namespace chute {

// A parameter or input is outside what the engine accepts. `field` is the
// parameter's name as the user spells it (for example "tilt_deg").
class InputError : public std::invalid_argument {
 public:
  InputError(std::string field, const std::string& reason)
      : std::invalid_argument(field + ": " + reason), field_(std::move(field)), reason_(reason) {}
  const std::string& field() const { return field_; }
  const std::string& reason() const { return reason_; }

 private:
  std::string field_;
  std::string reason_;
};

// The integration produced a non-finite value or an overlap beyond the set
// limit. It names the step and the particle (by its stable id).
class IntegrationError : public std::runtime_error {
 public:
  IntegrationError(std::int64_t step, std::int64_t particle_id, const std::string& reason)
      : std::runtime_error("step " + std::to_string(step) + ", particle " + std::to_string(particle_id) +
                           ": " + reason),
        step_(step),
        particle_id_(particle_id) {}
  std::int64_t step() const { return step_; }
  std::int64_t particle_id() const { return particle_id_; }

 private:
  std::int64_t step_;
  std::int64_t particle_id_;
};

// A number as a message shows it: 120, not 120.000000.
inline std::string format_number(double x) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.6g", x);
  return buffer;
}

}  // namespace chute
