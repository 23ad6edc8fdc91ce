#include "chuted/run_control.hpp"

#include <cmath>

namespace chute::server {

RunControl::RunControl(double initial_tilt_deg, double time_step, std::optional<double> run_time,
                       std::int64_t first_step, bool hold_at_start)
    : dt_(time_step), base_tilt_(initial_tilt_deg) {
  if (run_time) end_step_ = first_step + std::llround(*run_time / time_step);
  if (hold_at_start) hold_step_ = first_step;
}

double RunControl::tilt_for_step(std::int64_t step) const {
  if (!ramping_) return base_tilt_;
  const double span = std::abs(target_ - base_tilt_);
  const double moved = rate_ * (static_cast<double>(step + 1 - ramp_start_) * dt_);
  if (moved >= span) return target_;
  return target_ > base_tilt_ ? base_tilt_ + moved : base_tilt_ - moved;
}

void RunControl::apply(const v1::Request& request, std::int64_t step) {
  switch (request.command_case()) {
    case v1::Request::kSetTilt: {
      const auto& c = request.set_tilt();
      // The ramp starts from the tilt the last step (step - 1 -> step) used.
      const double current = tilt_for_step(step - 1);
      if (c.has_ramp_rate_deg_per_tau()) {
        base_tilt_ = current;
        ramping_ = true;
        target_ = c.tilt_deg();
        rate_ = c.ramp_rate_deg_per_tau();
        ramp_start_ = step;
      } else {
        base_tilt_ = c.tilt_deg();
        ramping_ = false;
      }
      break;
    }
    case v1::Request::kPause:
      paused_ = true;
      break;
    case v1::Request::kResume:
      paused_ = false;
      break;
    case v1::Request::kStop:
      stopped_ = true;
      break;
    case v1::Request::kHold: {
      const auto& h = request.hold();
      hold_step_ = h.has_step() ? h.step() : -1;
      hold_until_ = h.until_flow_state();
      hold_reached_ = h.reached_flow_state();
      break;
    }
    default:
      break;
  }
}

}  // namespace chute::server
