#pragma once
// Checks of a Request that need no run: a command is set, its values are in
// range. A failure names the field as the client spells it
// ("set_tilt.tilt_deg", "start_run.scene.pile_count").
#include <optional>
#include <string>

#include "chute/v1/commands.pb.h"
#include "chute_scenefile/run_config.hpp"

namespace chute::server {

struct RequestError {
  std::string field, reason;
};

// The run id a command addresses ("" for StartRun, Shutdown and a Status of every run).
std::string target_run_id(const v1::Request& request);
std::string command_name(const v1::Request& request);

// at_step / at_time: on a command to a run only, one of them, in range.
std::optional<RequestError> check_schedule(const v1::Request& request);

// Structural and range checks (not the run's existence). StartRun's scene
// is converted here: `config` receives it when the check passes.
std::optional<RequestError> check_request(const v1::Request& request, scenefile::RunConfig* config);

}  // namespace chute::server
