#pragma once
// The Request of each subcommand, built from its arguments only (no socket),
// so that tests and the protocol runner build exactly what chutectl sends.
#include <optional>
#include <string>

#include "chute/v1/commands.pb.h"
#include "chute/v1/run.pb.h"

namespace chute::client {

struct StartOptions {
  std::string preset;      // empty: none (the engine's defaults, or the scene file's)
  std::string scene_file;  // empty: none
  std::optional<long long> n;
  std::optional<double> theta;
  std::optional<double> run_time;
  // From a saved state instead of a fresh pour (at most one of them):
  std::string from_run;                // fork this run of the same server...
  std::optional<long long> from_step;  // ...at its latest checkpoint at or before this step
  std::string checkpoint_file;         // a checkpoint file on the server's machine
  std::string lammps_data_file;        // a LAMMPS data file on the server's machine
  bool hold_at_start = false;          // held at its first step until a Hold moves it
  std::string label;                   // StartRun.label
  std::string scene_json;              // a scene as JSON text (a campaign point's); overrides below it apply
};

// An enum value's name without its prefix, as the CLI prints it:
// FLOW_STATE_STEADY -> STEADY, RUN_PHASE_RUNNING -> RUNNING.
std::string flow_state_name(v1::FlowState state);
std::string run_phase_name(v1::RunPhase phase);
// The flow state with the windows it was judged over, as the CLI prints it:
// "STEADY (1 tau, trend 20 tau)"; the bare name while nothing was judged.
std::string flow_state_text(v1::FlowState state, double window_tau, double trend_window_tau);

// Throws ClientError(kUsage) for an unreadable or invalid scene file.
v1::Request start_request(const StartOptions& options);
v1::Request tilt_request(const std::string& run_id, double theta, std::optional<double> rate);
v1::Request pause_request(const std::string& run_id);
v1::Request resume_request(const std::string& run_id);
v1::Request stop_request(const std::string& run_id);
v1::Request status_request(const std::string& run_id);  // empty: every run
// Status of one run with its latest stream message of each kind (a late join).
v1::Request status_with_latest_request(const std::string& run_id);
v1::Request checkpoint_request(const std::string& run_id);
// Holds the run at `step`, or at the first classification finding `until`;
// neither: releases it.
v1::Request hold_request(const std::string& run_id, std::optional<long long> step,
                         v1::FlowState until = v1::FLOW_STATE_UNSPECIFIED);
// Applies `request` after this step, or at this simulated time [tau].
v1::Request& schedule_at_step(v1::Request& request, long long step);
v1::Request& schedule_at_time(v1::Request& request, double time);

// The Protobuf JSON mapping on one line, with proto field names.
std::string to_json_line(const google::protobuf::Message& message);

}  // namespace chute::client
