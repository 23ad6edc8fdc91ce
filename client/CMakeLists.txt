# chutectl, the command-line client of chuted, and chute_client, its
# testable parts (requests, sockets, protocol files, HDF5 recording, watch).
find_package(cppzmq REQUIRED)
find_package(CLI11 REQUIRED CONFIG)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(tomlplusplus REQUIRED)

add_library(chute_client STATIC
  chute_client/command_client.cpp
  chute_client/curve_keys.cpp
  chute_client/requests.cpp
  chute_client/start.cpp
  chute_client/stream.cpp
  chute_client/series.cpp
  chute_client/recorder.cpp
  chute_client/recording_metadata.cpp
  chute_client/record.cpp
  chute_client/protocol.cpp
  chute_client/protocol_runner.cpp
  chute_client/watch.cpp
  chute_client/session.cpp
  chute_client/campaign_file.cpp
  chute_client/campaign_runner.cpp
  chute_client/cli.cpp
  chute_client/inspect.cpp
  chute_client/plot.cpp
)
target_include_directories(chute_client PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
set_source_files_properties(chute_client/cli.cpp chute_client/recorder.cpp PROPERTIES
  COMPILE_DEFINITIONS CHUTE_VERSION="${PROJECT_VERSION}")
# chutectl plot runs the Python package from the source tree.
set_source_files_properties(chute_client/plot.cpp PROPERTIES
  COMPILE_DEFINITIONS CHUTE_PYTHON_DIR="${PROJECT_SOURCE_DIR}/python")
# HDF5 is public: recorder users (the tests) read the files back with it.
target_link_libraries(chute_client PUBLIC chute_proto chute_scenejson chute_files cppzmq HDF5::HDF5
  PRIVATE CLI11::CLI11 tomlplusplus::tomlplusplus chute_warnings)

add_executable(chutectl chutectl.cpp)
target_link_libraries(chutectl PRIVATE chute_client chute_warnings)
