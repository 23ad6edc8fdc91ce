# Scene files and presets, in two libraries:
# - chute_scenejson: the JSON mapping of chute.v1.Scene. Protobuf only, no
#   engine, so that the client reads and writes scene files without it.
# - chute_scenefile: presets and the conversion of a Scene to the engine's
#   structs (RunConfig), for the server and chute-run. No network.
add_library(chute_scenejson STATIC
  chute_scenejson/scene_json.cpp
)
target_include_directories(chute_scenejson PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(chute_scenejson PUBLIC chute_proto PRIVATE chute_warnings)

add_library(chute_scenefile STATIC
  chute_scenefile/run_config.cpp
  chute_scenefile/presets.cpp
  chute_scenefile/scene_file.cpp
)
target_include_directories(chute_scenefile PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(chute_scenefile PUBLIC chute_scenejson chute_engine chute_proto PRIVATE chute_warnings)
