// libFuzzer: a scene file's JSON, read or refused with a SceneError.
#include <cstddef>
#include <cstdint>
#include <string>

#include "chute_scenefile/scene_file.hpp"
#include "chute_scenejson/scene_error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    (void)chute::scenefile::parse_scene_json(std::string(reinterpret_cast<const char*>(data), size), "fuzz");
  } catch (const chute::scenefile::SceneError&) {
  }
  return 0;
}
