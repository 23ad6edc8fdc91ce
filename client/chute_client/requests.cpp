#include "chute_client/requests.hpp"

#include <google/protobuf/util/json_util.h>

#include <fstream>
#include <sstream>

#include "chute_client/errors.hpp"
#include "chute_scenejson/scene_error.hpp"
#include "chute_scenejson/scene_json.hpp"

namespace chute::client {

v1::Request start_request(const StartOptions& options) {
  v1::Request request;
  v1::StartRun* start = request.mutable_start_run();
  v1::Scene* scene = start->mutable_scene();
  if (!options.scene_file.empty()) {
    std::ifstream in(options.scene_file);
    if (!in) throw ClientError(kUsage, "cannot read scene file " + options.scene_file);
    std::stringstream text;
    text << in.rdbuf();
    try {
      *scene = scenefile::scene_from_json(text.str(), options.scene_file);
    } catch (const scenefile::SceneError& e) {
      throw ClientError(kUsage, e.what());
    }
  }
  if (!options.scene_json.empty()) {
    try {
      scene->MergeFrom(scenefile::scene_from_json(options.scene_json, "the scene"));
    } catch (const scenefile::SceneError& e) {
      throw ClientError(kUsage, e.what());
    }
  }
  if (!options.preset.empty()) scene->set_preset(options.preset);
  if (options.n) scene->set_pile_count(*options.n);
  if (options.theta) scene->set_tilt_deg(*options.theta);
  if (options.run_time) start->set_run_time(*options.run_time);
  const int origins =
      !options.from_run.empty() + !options.checkpoint_file.empty() + !options.lammps_data_file.empty();
  if (origins > 1)
    throw ClientError(kUsage, "start: give at most one of --from, --checkpoint-file, --lammps-data");
  if (options.from_step && options.from_run.empty())
    throw ClientError(kUsage, "start: --at-step needs --from RUN");
  if (!options.from_run.empty()) {
    if (!options.preset.empty())
      throw ClientError(kUsage, "start: a fork (--from) takes the source run's scene, not --preset");
    start->mutable_fork()->set_run_id(options.from_run);
    if (options.from_step) start->mutable_fork()->set_at_step(*options.from_step);
  }
  if (!options.checkpoint_file.empty()) start->set_checkpoint_file(options.checkpoint_file);
  if (!options.lammps_data_file.empty()) start->set_lammps_data_file(options.lammps_data_file);
  start->set_hold_at_start(options.hold_at_start);
  start->set_label(options.label);
  return request;
}

v1::Request tilt_request(const std::string& run_id, double theta, std::optional<double> rate) {
  v1::Request request;
  v1::SetTilt* tilt = request.mutable_set_tilt();
  tilt->set_run_id(run_id);
  tilt->set_tilt_deg(theta);
  if (rate) tilt->set_ramp_rate_deg_per_tau(*rate);
  return request;
}

v1::Request pause_request(const std::string& run_id) {
  v1::Request request;
  request.mutable_pause()->set_run_id(run_id);
  return request;
}
v1::Request resume_request(const std::string& run_id) {
  v1::Request request;
  request.mutable_resume()->set_run_id(run_id);
  return request;
}
v1::Request stop_request(const std::string& run_id) {
  v1::Request request;
  request.mutable_stop()->set_run_id(run_id);
  return request;
}
v1::Request status_request(const std::string& run_id) {
  v1::Request request;
  request.mutable_status()->set_run_id(run_id);
  return request;
}
v1::Request status_with_latest_request(const std::string& run_id) {
  v1::Request request = status_request(run_id);
  request.mutable_status()->set_latest(true);
  return request;
}
v1::Request checkpoint_request(const std::string& run_id) {
  v1::Request request;
  request.mutable_checkpoint()->set_run_id(run_id);
  return request;
}

v1::Request hold_request(const std::string& run_id, std::optional<long long> step, v1::FlowState until) {
  v1::Request request;
  v1::Hold* hold = request.mutable_hold();
  hold->set_run_id(run_id);
  if (step) hold->set_step(*step);
  hold->set_until_flow_state(until);
  return request;
}

v1::Request& schedule_at_step(v1::Request& request, long long step) {
  request.clear_at_time();
  request.set_at_step(step);
  return request;
}

v1::Request& schedule_at_time(v1::Request& request, double time) {
  request.clear_at_step();
  request.set_at_time(time);
  return request;
}

std::string to_json_line(const google::protobuf::Message& message) {
  google::protobuf::util::JsonPrintOptions options;
  options.preserve_proto_field_names = true;
  std::string json;
  (void)google::protobuf::util::MessageToJsonString(message, &json, options);
  return json;
}

namespace {
std::string without_prefix(const std::string& name, const std::string& prefix) {
  return name.rfind(prefix, 0) == 0 ? name.substr(prefix.size()) : name;
}
}  // namespace

std::string flow_state_name(v1::FlowState state) {
  return without_prefix(v1::FlowState_Name(state), "FLOW_STATE_");
}
std::string flow_state_text(v1::FlowState state, double window_tau, double trend_window_tau) {
  std::string text = flow_state_name(state);
  if (!(window_tau > 0.0)) return text;
  std::ostringstream windows;
  windows << " (" << window_tau << " tau";
  if (trend_window_tau > 0.0) windows << ", trend " << trend_window_tau << " tau";
  return text + windows.str() + ")";
}
std::string run_phase_name(v1::RunPhase phase) {
  return without_prefix(v1::RunPhase_Name(phase), "RUN_PHASE_");
}

}  // namespace chute::client
