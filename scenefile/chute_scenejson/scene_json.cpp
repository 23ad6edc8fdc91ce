#include "chute_scenejson/scene_json.hpp"

#include <google/protobuf/util/json_util.h>

#include <stdexcept>

#include "chute_scenejson/scene_error.hpp"

namespace chute::scenefile {

v1::Scene scene_from_json(const std::string& json, const std::string& source) {
  google::protobuf::util::JsonParseOptions options;
  options.ignore_unknown_fields = false;
  v1::Scene scene;
  const auto status = google::protobuf::util::JsonStringToMessage(json, &scene, options);
  // Protobuf's message names the offending field or the position of a syntax error.
  if (!status.ok()) throw SceneError("", "invalid scene JSON: " + std::string(status.message()), source);
  return scene;
}

std::string to_json(const v1::Scene& scene) {
  google::protobuf::util::JsonPrintOptions options;
  options.add_whitespace = true;
  options.preserve_proto_field_names = true;
  std::string json;
  const auto status = google::protobuf::util::MessageToJsonString(scene, &json, options);
  if (!status.ok()) throw std::logic_error("Scene to JSON: " + std::string(status.message()));
  return json;
}

}  // namespace chute::scenefile
