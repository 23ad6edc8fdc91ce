#pragma once
// The Request of each subcommand, built from its arguments only (no socket),
// so that tests and the protocol runner build exactly what chutectl sends.
#include <optional>
#include <string>

#include "chute/v1/commands.pb.h"

namespace chute::client {

struct StartOptions {
  std::string preset;      // empty: none (the engine's defaults, or the scene file's)
  std::string scene_file;  // empty: none
  std::optional<long long> n;
  std::optional<double> theta;
  std::optional<double> run_time;
};

// Throws ClientError(kUsage) for an unreadable or invalid scene file.
v1::Request start_request(const StartOptions& options);
v1::Request tilt_request(const std::string& run_id, double theta, std::optional<double> rate);
v1::Request pause_request(const std::string& run_id);
v1::Request resume_request(const std::string& run_id);
v1::Request stop_request(const std::string& run_id);
v1::Request status_request(const std::string& run_id);  // empty: every run
v1::Request checkpoint_request(const std::string& run_id);

// The Protobuf JSON mapping on one line, with proto field names.
std::string to_json_line(const google::protobuf::Message& message);

}  // namespace chute::client
