#include "chute_client/requests.hpp"

#include <google/protobuf/util/json_util.h>

#include "chute_client/errors.hpp"
#include "chute_scenefile/scene_error.hpp"
#include "chute_scenefile/scene_json.hpp"

#include <fstream>
#include <sstream>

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
  if (!options.preset.empty()) scene->set_preset(options.preset);
  if (options.n) scene->set_pile_count(*options.n);
  if (options.theta) scene->set_tilt_deg(*options.theta);
  if (options.run_time) start->set_run_time(*options.run_time);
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
v1::Request checkpoint_request(const std::string& run_id) {
  v1::Request request;
  request.mutable_checkpoint()->set_run_id(run_id);
  return request;
}

std::string to_json_line(const google::protobuf::Message& message) {
  google::protobuf::util::JsonPrintOptions options;
  options.preserve_proto_field_names = true;
  std::string json;
  (void)google::protobuf::util::MessageToJsonString(message, &json, options);
  return json;
}

}  // namespace chute::client
