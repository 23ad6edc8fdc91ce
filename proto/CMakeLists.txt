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
# chute_proto/: small helpers over the schema that server and clients share.
target_include_directories(chute_proto PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(chute_proto PUBLIC protobuf::libprotobuf)

# The schema compiled to Python, for the Python package python/chute:
# the modules land in <build>/python/chute/v1/ (chute.v1.commands_pb2, ...),
# which the package adds to itself when <build>/python is on sys.path.
set(CHUTE_PYTHON_PROTO_DIR ${PROJECT_BINARY_DIR}/python)
file(MAKE_DIRECTORY ${CHUTE_PYTHON_PROTO_DIR})
protobuf_generate(LANGUAGE python OUT_VAR chute_proto_python
                  PROTOS chute/v1/scene.proto chute/v1/run.proto chute/v1/commands.proto
                         chute/v1/event_log.proto chute/v1/stream.proto chute/v1/campaign.proto
                  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
                  PROTOC_OUT_DIR ${CHUTE_PYTHON_PROTO_DIR})
add_custom_target(chute_proto_python ALL DEPENDS ${chute_proto_python})
set(CHUTE_PYTHON_PROTO_DIR ${CHUTE_PYTHON_PROTO_DIR} PARENT_SCOPE)
