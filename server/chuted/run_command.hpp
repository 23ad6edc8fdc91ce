#pragma once
// A command to a run, as the run applies it: converted from its Request
// (as received, or as its event-log record holds it) by command_of, the
// one place that reads a Request's oneof for a run.
#include <cstdint>
#include <optional>

#include "chute/v1/commands.pb.h"
#include "chute/v1/run.pb.h"

namespace chute::server {

struct RunCommand {
  enum class Kind { none, start_run, set_tilt, pause, resume, stop, checkpoint, hold };
  Kind kind = Kind::none;
  // set_tilt: the target, and the ramp's rate [deg / tau] (none: a step change).
  double tilt_deg = 0.0;
  std::optional<double> ramp_rate;
  // hold: the step to integrate up to (none: no limit), or the flow state to
  // wait for; on a Hold the server logged itself, the state that was reached.
  std::optional<std::int64_t> hold_step;
  v1::FlowState hold_until = v1::FLOW_STATE_UNSPECIFIED;
  v1::FlowState hold_reached = v1::FLOW_STATE_UNSPECIFIED;
  bool logged_by_server = false;  // a Hold with request_id 0 (flow state reached)
};

RunCommand command_of(const v1::Request& request);

}  // namespace chute::server
