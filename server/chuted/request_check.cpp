#include "chuted/request_check.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>

#include "chute/errors.hpp"
#include "chute/tilt.hpp"
#include "chute_proto/command_values.hpp"
#include "chute_scenejson/scene_error.hpp"

namespace chute::server {

std::string target_run_id(const v1::Request& r) {
  switch (r.command_case()) {
    case v1::Request::kSetTilt:
      return r.set_tilt().run_id();
    case v1::Request::kPause:
      return r.pause().run_id();
    case v1::Request::kResume:
      return r.resume().run_id();
    case v1::Request::kStop:
      return r.stop().run_id();
    case v1::Request::kStatus:
      return r.status().run_id();
    case v1::Request::kCheckpoint:
      return r.checkpoint().run_id();
    case v1::Request::kHold:
      return r.hold().run_id();
    default:
      return "";
  }
}

std::string command_name(const v1::Request& r) {
  switch (r.command_case()) {
    case v1::Request::kStartRun:
      return "start_run";
    case v1::Request::kSetTilt:
      return "set_tilt";
    case v1::Request::kPause:
      return "pause";
    case v1::Request::kResume:
      return "resume";
    case v1::Request::kStop:
      return "stop";
    case v1::Request::kStatus:
      return "status";
    case v1::Request::kCheckpoint:
      return "checkpoint";
    case v1::Request::kShutdown:
      return "shutdown";
    case v1::Request::kHold:
      return "hold";
    default:
      return "";
  }
}

std::optional<RequestError> check_schedule(const v1::Request& r) {
  if (!r.has_at_step() && !r.has_at_time()) return std::nullopt;
  switch (r.command_case()) {
    case v1::Request::kSetTilt:
    case v1::Request::kPause:
    case v1::Request::kResume:
    case v1::Request::kStop:
    case v1::Request::kCheckpoint:
    case v1::Request::kHold:
      break;
    default:
      return RequestError{
          r.has_at_step() ? "at_step" : "at_time",
          "only commands to a run (set_tilt, pause, resume, stop, checkpoint, hold) can be scheduled, "
          "not " +
              command_name(r)};
  }
  if (r.has_at_step() && r.has_at_time()) return RequestError{"at_time", "give at_step or at_time, not both"};
  if (r.has_at_step() && r.at_step() < 0)
    return RequestError{"at_step", "must be a step >= 0, got " + std::to_string(r.at_step())};
  if (r.has_at_time() && !(std::isfinite(r.at_time()) && r.at_time() >= 0.0 && r.at_time() < 1e12))
    return RequestError{"at_time",
                        "must be a simulated time in [0, 1e12) tau, got " + format_number(r.at_time())};
  return std::nullopt;
}

std::optional<RequestError> check_run_id(const std::string& field, const std::string& id) {
  const bool fits = id.size() <= kMaxRunIdLength && std::all_of(id.begin(), id.end(), [](char c) {
                      return std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '-';
                    });
  if (fits) return std::nullopt;
  return RequestError{field, "not a run id (at most " + std::to_string(kMaxRunIdLength) +
                                 " of A-Z a-z 0-9 . _ -), got " + std::to_string(id.size()) + " bytes"};
}

std::optional<RequestError> check_text(const std::string& field, const std::string& text,
                                       std::size_t max_bytes) {
  if (text.size() > max_bytes)
    return RequestError{
        field, "at most " + std::to_string(max_bytes) + " bytes, got " + std::to_string(text.size())};
  for (const char c : text)
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f)
      return RequestError{field, "no control characters"};
  return std::nullopt;
}

std::optional<RequestError> check_request(const v1::Request& r, scenefile::RunConfig* config) {
  const std::string name = command_name(r);
  if (name.empty())
    return RequestError{"command",
                        "no command set (expected one of start_run, set_tilt, pause, "
                        "resume, stop, status, checkpoint, hold, shutdown)"};
  if (auto error = check_run_id(name + ".run_id", target_run_id(r))) return error;
  if (auto error = check_schedule(r)) return error;
  switch (r.command_case()) {
    case v1::Request::kStartRun: {
      const auto& s = r.start_run();
      if (auto error = check_text("start_run.label", s.label(), kMaxLabelLength)) return error;
      if (s.has_fork()) {
        if (s.fork().run_id().empty()) return RequestError{"start_run.fork.run_id", "required"};
        if (auto error = check_run_id("start_run.fork.run_id", s.fork().run_id())) return error;
        if (s.fork().has_at_step() && s.fork().at_step() < 0)
          return RequestError{"start_run.fork.at_step",
                              "must be a step >= 0, got " + std::to_string(s.fork().at_step())};
        if (!s.scene().preset().empty())
          return RequestError{"start_run.scene.preset",
                              "a fork takes its scene from the source run; give only the fields that change"};
        // The scene is the source's with these changes: the server converts it.
      } else {
        if (s.has_checkpoint_file() && s.checkpoint_file().empty())
          return RequestError{"start_run.checkpoint_file", "empty path"};
        if (s.has_lammps_data_file() && s.lammps_data_file().empty())
          return RequestError{"start_run.lammps_data_file", "empty path"};
        if (auto error = check_text("start_run.checkpoint_file", s.checkpoint_file(), kMaxPathLength))
          return error;
        if (auto error = check_text("start_run.lammps_data_file", s.lammps_data_file(), kMaxPathLength))
          return error;
        try {
          *config = scenefile::to_run_config(s.scene());
        } catch (const scenefile::SceneError& e) {
          return RequestError{"start_run.scene." + e.field(), e.reason()};
        }
      }
      if (s.has_run_time() && !(std::isfinite(s.run_time()) && s.run_time() > 0.0))
        return RequestError{"start_run.run_time",
                            "must be a positive number of tau, got " + format_number(s.run_time())};
      if (s.has_run_time() && !s.has_fork() && s.run_time() / config->scene.engine.time_step > 1e15)
        return RequestError{"start_run.run_time", "too many steps"};
      return std::nullopt;
    }
    case v1::Request::kSetTilt: {
      const auto& c = r.set_tilt();
      if (c.run_id().empty()) return RequestError{"set_tilt.run_id", "required"};
      if (!c.has_tilt_deg()) return RequestError{"set_tilt.tilt_deg", "required"};
      if (const auto problem = tilt_problem(c.tilt_deg())) return RequestError{"set_tilt.tilt_deg", *problem};
      if (c.has_ramp_rate_deg_per_tau() && !proto::is_ramp_rate(c.ramp_rate_deg_per_tau()))
        return RequestError{"set_tilt.ramp_rate_deg_per_tau", std::string(proto::kRampRateRule) + ", got " +
                                                                  format_number(c.ramp_rate_deg_per_tau())};
      return std::nullopt;
    }
    case v1::Request::kHold: {
      const auto& h = r.hold();
      if (h.run_id().empty()) return RequestError{"hold.run_id", "required"};
      if (h.has_step() && h.step() < 0)
        return RequestError{"hold.step", "must be a step >= 0, got " + std::to_string(h.step())};
      if (h.reached_flow_state() != v1::FLOW_STATE_UNSPECIFIED)
        return RequestError{"hold.reached_flow_state", "set by the server only, on the Hold it logs"};
      if (!v1::FlowState_IsValid(h.until_flow_state()))
        return RequestError{"hold.until_flow_state",
                            "unknown flow state " + std::to_string(h.until_flow_state())};
      return std::nullopt;
    }
    case v1::Request::kPause:
    case v1::Request::kResume:
    case v1::Request::kStop:
    case v1::Request::kCheckpoint:
      if (target_run_id(r).empty()) return RequestError{name + ".run_id", "required"};
      return std::nullopt;
    default:
      return std::nullopt;
  }
}

}  // namespace chute::server
