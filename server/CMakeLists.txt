# chuted: the service. chute_server holds everything but main(), so that the
# tests can run a server in-process.
find_package(cppzmq REQUIRED)
find_package(fmt REQUIRED)
find_package(CLI11 REQUIRED)
# The link between chuted and a run's MPI job (chute-ranks in apps/).
add_library(chute_rank_link STATIC chute_ranklink/rank_link.cpp)
target_include_directories(chute_rank_link PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(chute_rank_link PUBLIC chute_engine cppzmq PRIVATE chute_warnings)

add_library(chute_server STATIC
  chuted/rank_job.cpp
  chuted/admission.cpp
  chuted/curve_auth.cpp
  chuted/dispatcher.cpp
  chuted/log.cpp
  chuted/logged_requests.cpp
  chuted/options.cpp
  chuted/request_check.cpp
  chuted/request_head.cpp
  chuted/run.cpp
  chuted/run_command.cpp
  chuted/run_control.cpp
  chuted/run_loop.cpp
  chuted/run_maker.cpp
  chuted/run_measurements.cpp
  chuted/run_dir.cpp
  chuted/run_origin.cpp
  chuted/run_publisher.cpp
  chuted/run_registry.cpp
  chuted/run_replay.cpp
  chuted/server.cpp
  chuted/stream_cache.cpp
  chuted/stream_convert.cpp
  chuted/transport.cpp
)
target_include_directories(chute_server PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(chute_server PUBLIC chute_engine chute_domain_grid chute_rank_link chute_io chute_scenefile chute_eventlog chute_proto cppzmq
  fmt::fmt PRIVATE chute_warnings CLI11::CLI11)

add_executable(chuted main.cpp)
target_link_libraries(chuted PRIVATE chute_server chute_warnings CLI11::CLI11)
target_compile_definitions(chuted PRIVATE CHUTE_VERSION="${PROJECT_VERSION}")
