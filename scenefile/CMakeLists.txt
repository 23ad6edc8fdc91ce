# Scene files and presets: the boundary between chute.v1.Scene and the
# engine's structs. Knows Protobuf and the engine, no network.
add_library(chute_scenefile STATIC
  chute_scenefile/run_config.cpp
  chute_scenefile/presets.cpp
  chute_scenefile/scene_json.cpp
)
target_include_directories(chute_scenefile PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(chute_scenefile PUBLIC chute_engine chute_proto PRIVATE chute_warnings)
