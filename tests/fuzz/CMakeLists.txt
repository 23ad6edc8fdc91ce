# libFuzzer harnesses of the readers of outside input (CHUTE_FUZZ, clang):
# tests/fuzz.sh seeds each from the project's examples and fuzz_seeds, runs
# it for a stated time and reports its source coverage (llvm-cov).
function(chute_fuzzer name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${ARGN})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endfunction()

chute_fuzzer(fuzz_request_frame chute_server)
chute_fuzzer(fuzz_scene_json chute_scenefile)
chute_fuzzer(fuzz_protocol chute_client)
chute_fuzzer(fuzz_campaign_file chute_client)
chute_fuzzer(fuzz_event_log chute_eventlog)
chute_fuzzer(fuzz_checkpoint chute_io)
chute_fuzzer(fuzz_lammps_data chute_io)

add_executable(fuzz_seeds fuzz_seeds.cpp)
target_include_directories(fuzz_seeds PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(fuzz_seeds PRIVATE chute_server chute_client chute_io chute_eventlog)
