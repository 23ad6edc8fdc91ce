# The schema, compiled to C++. The generated code is not ours to fix, so it
# is built without chute_warnings, and its headers are a SYSTEM include
# directory so that targets compiling with -Werror do not fail on them.
find_package(Protobuf REQUIRED)

add_library(chute_proto STATIC
  chute/v1/scene.proto
  chute/v1/run.proto
  chute/v1/commands.proto
  chute/v1/event_log.proto
  chute/v1/stream.proto
  chute/v1/campaign.proto
)
protobuf_generate(TARGET chute_proto LANGUAGE cpp)
target_include_directories(chute_proto SYSTEM PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(chute_proto PUBLIC protobuf::libprotobuf)
