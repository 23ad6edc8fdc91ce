#pragma once
// Scene files: the Protobuf JSON mapping of chute.v1.Scene, so that files
// and wire messages share one schema. Knows Protobuf only, not the engine
// (scene_file.hpp in chute_scenefile turns a file into a RunConfig). Unknown fields are errors, not
// ignored: a misspelt "tilt_dge" must not silently run at the default.
// Files use the proto field names ("pile_count"), as to_json writes them and
// errors name them; the parser also takes the lowerCamelCase JSON names.
// 64-bit integers may be numbers or strings (to_json writes strings, as
// the mapping prescribes).
#include <string>

#include "chute/v1/scene.pb.h"

namespace chute::scenefile {

// `source` names the text in errors (a path, "request 12").
v1::Scene scene_from_json(const std::string& json, const std::string& source);

// Indented, with the proto field names (as errors name them) and every set field.
std::string to_json(const v1::Scene& scene);

}  // namespace chute::scenefile
