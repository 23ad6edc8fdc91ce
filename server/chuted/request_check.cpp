#include "chuted/request_check.hpp"

#include <cmath>

#include "chute/errors.hpp"
#include "chute_scenefile/scene_error.hpp"

namespace chute::server {

std::string target_run_id(const v1::Request& r) {
  switch (r.command_case()) {
    case v1::Request::kSetTilt: return r.set_tilt().run_id();
    case v1::Request::kPause: return r.pause().run_id();
    case v1::Request::kResume: return r.resume().run_id();
    case v1::Request::kStop: return r.stop().run_id();
    case v1::Request::kStatus: return r.status().run_id();
    case v1::Request::kCheckpoint: return r.checkpoint().run_id();
    default: return "";
  }
}

std::string command_name(const v1::Request& r) {
  switch (r.command_case()) {
    case v1::Request::kStartRun: return "start_run";
    case v1::Request::kSetTilt: return "set_tilt";
    case v1::Request::kPause: return "pause";
    case v1::Request::kResume: return "resume";
    case v1::Request::kStop: return "stop";
    case v1::Request::kStatus: return "status";
    case v1::Request::kCheckpoint: return "checkpoint";
    case v1::Request::kShutdown: return "shutdown";
    default: return "";
  }
}

std::optional<RequestError> check_request(const v1::Request& r, scenefile::RunConfig* config) {
  const std::string name = command_name(r);
  if (name.empty()) return RequestError{"command", "no command set (expected one of start_run, set_tilt, pause, "
                                                   "resume, stop, status, checkpoint, shutdown)"};
  switch (r.command_case()) {
    case v1::Request::kStartRun: {
      const auto& s = r.start_run();
      try {
        *config = scenefile::to_run_config(s.scene());
      } catch (const InputError& e) {
        return RequestError{"start_run.scene." + e.field(), e.reason()};
      }
      if (s.has_run_time() && !(std::isfinite(s.run_time()) && s.run_time() > 0.0))
        return RequestError{"start_run.run_time", "must be a positive number of tau, got " + format_number(s.run_time())};
      if (s.has_run_time() && s.run_time() / config->scene.engine.time_step > 1e15)
        return RequestError{"start_run.run_time", "too many steps"};
      return std::nullopt;
    }
    case v1::Request::kSetTilt: {
      const auto& c = r.set_tilt();
      if (c.run_id().empty()) return RequestError{"set_tilt.run_id", "required"};
      if (!c.has_tilt_deg()) return RequestError{"set_tilt.tilt_deg", "required"};
      if (!(c.tilt_deg() >= 0.0 && c.tilt_deg() < 90.0))
        return RequestError{"set_tilt.tilt_deg", "tilt must be in [0, 90) degrees, got " + format_number(c.tilt_deg())};
      if (c.has_ramp_rate_deg_per_tau() &&
          !(std::isfinite(c.ramp_rate_deg_per_tau()) && c.ramp_rate_deg_per_tau() > 0.0))
        return RequestError{"set_tilt.ramp_rate_deg_per_tau",
                            "must be a positive rate in deg/tau, got " + format_number(c.ramp_rate_deg_per_tau())};
      return std::nullopt;
    }
    case v1::Request::kPause:
    case v1::Request::kResume:
    case v1::Request::kStop:
    case v1::Request::kCheckpoint:
      if (target_run_id(r).empty()) return RequestError{name + ".run_id", "required"};
      return std::nullopt;
    default: return std::nullopt;
  }
}

}  // namespace chute::server
