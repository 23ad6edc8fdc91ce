#pragma once
// The seed paper's scenes by name. A preset is a partial Scene: what defines
// that experiment, with the engine's defaults for the rest and the user's
// overrides on top (to_run_config applies them in that order).
#include <string>
#include <vector>

#include "chute/v1/scene.pb.h"

namespace chute::scenefile {

std::vector<std::string> preset_names();

// SceneError (field "preset") for an unknown name.
v1::Scene preset(const std::string& name);

}  // namespace chute::scenefile
