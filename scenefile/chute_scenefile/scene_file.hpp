#pragma once
// Scene files read into the engine's structs: the JSON mapping
// (chute_scenejson) followed by to_run_config, with errors that name the
// file and the Scene field.
#include <string>

#include "chute_scenefile/run_config.hpp"

namespace chute::scenefile {

// `source` names the text in errors (a path, "request 12").
RunConfig parse_scene_json(const std::string& json, const std::string& source);
RunConfig load_scene_file(const std::string& path);

}  // namespace chute::scenefile
