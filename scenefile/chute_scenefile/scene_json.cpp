#include "chute_scenefile/scene_json.hpp"

#include <google/protobuf/util/json_util.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include "chute_scenefile/scene_error.hpp"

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

RunConfig parse_scene_json(const std::string& json, const std::string& source) {
  const v1::Scene scene = scene_from_json(json, source);
  try {
    return to_run_config(scene);
  } catch (const SceneError& e) {
    throw SceneError(e.field(), e.reason(), source);
  }
}

RunConfig load_scene_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw SceneError("", std::string("cannot open scene file: ") + std::strerror(errno), path);
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw SceneError("", "cannot read scene file", path);
  return parse_scene_json(text.str(), path);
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
