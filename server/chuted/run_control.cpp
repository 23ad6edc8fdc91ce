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

void RunControl::apply(const RunCommand& command, std::int64_t step) {
  switch (command.kind) {
    case RunCommand::Kind::set_tilt: {
      // The ramp starts from the tilt the last step (step - 1 -> step) used.
      const double current = tilt_for_step(step - 1);
      if (command.ramp_rate) {
        base_tilt_ = current;
        ramping_ = true;
        target_ = command.tilt_deg;
        rate_ = *command.ramp_rate;
        ramp_start_ = step;
      } else {
        base_tilt_ = command.tilt_deg;
        ramping_ = false;
      }
      break;
    }
    case RunCommand::Kind::pause:
      paused_ = true;
      break;
    case RunCommand::Kind::resume:
      paused_ = false;
      break;
    case RunCommand::Kind::stop:
      stopped_ = true;
      break;
    case RunCommand::Kind::hold:
      hold_step_ = command.hold_step.value_or(-1);
      hold_until_ = command.hold_until;
      hold_reached_ = command.hold_reached;
      break;
    default:
      break;
  }
}

void RunControl::apply(const v1::Request& request, std::int64_t step) { apply(command_of(request), step); }

}  // namespace chute::server
