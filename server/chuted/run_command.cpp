#include "chuted/run_command.hpp"

namespace chute::server {

RunCommand command_of(const v1::Request& request) {
  RunCommand c;
  using K = RunCommand::Kind;
  switch (request.command_case()) {
    case v1::Request::kStartRun:
      c.kind = K::start_run;
      break;
    case v1::Request::kSetTilt:
      c.kind = K::set_tilt;
      c.tilt_deg = request.set_tilt().tilt_deg();
      if (request.set_tilt().has_ramp_rate_deg_per_tau())
        c.ramp_rate = request.set_tilt().ramp_rate_deg_per_tau();
      break;
    case v1::Request::kPause:
      c.kind = K::pause;
      break;
    case v1::Request::kResume:
      c.kind = K::resume;
      break;
    case v1::Request::kStop:
      c.kind = K::stop;
      break;
    case v1::Request::kCheckpoint:
      c.kind = K::checkpoint;
      break;
    case v1::Request::kHold: {
      const v1::Hold& h = request.hold();
      c.kind = K::hold;
      if (h.has_step()) c.hold_step = h.step();
      c.hold_until = h.until_flow_state();
      c.hold_reached = h.reached_flow_state();
      c.logged_by_server = request.request_id() == 0;
      break;
    }
    default:
      break;
  }
  return c;
}

}  // namespace chute::server
