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

inline constexpr std::size_t kMaxRunIdLength = 64;
inline constexpr std::size_t kMaxLabelLength = 200;
inline constexpr std::size_t kMaxPathLength = 4096;

// A run id is at most kMaxRunIdLength of A-Z a-z 0-9 . _ - (empty passes:
// "every run" or "none").
std::optional<RequestError> check_run_id(const std::string& field, const std::string& id);
// A client's free text (a label, a file path): at most max_bytes, without
// control characters.
std::optional<RequestError> check_text(const std::string& field, const std::string& text,
                                       std::size_t max_bytes);

// The run id a command addresses ("" for StartRun, Shutdown and a Status of every run).
std::string target_run_id(const v1::Request& request);
std::string command_name(const v1::Request& request);

// at_step / at_time: on a command to a run only, one of them, in range.
std::optional<RequestError> check_schedule(const v1::Request& request);

// Structural and range checks (not the run's existence). StartRun's scene
// is converted here: `config` receives it when the check passes.
std::optional<RequestError> check_request(const v1::Request& request, scenefile::RunConfig* config);

}  // namespace chute::server
