#include "chute_scenefile/scene_file.hpp"

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include "chute_scenejson/scene_error.hpp"
#include "chute_scenejson/scene_json.hpp"

namespace chute::scenefile {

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

}  // namespace chute::scenefile
