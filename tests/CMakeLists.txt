find_package(GTest REQUIRED)
include(GoogleTest)

# One executable per suite. Suites labelled "physics-long" are the long
# validation runs, left out of the default `ctest` run (see README).
function(chute_test name)
  cmake_parse_arguments(ARG "" "LABEL" "" ${ARGN})
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE chute_engine chute_warnings GTest::gtest_main)
  if(ARG_LABEL)
    gtest_discover_tests(${name} PROPERTIES LABELS ${ARG_LABEL} DISCOVERY_TIMEOUT 60)
  else()
    gtest_discover_tests(${name} PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)
  endif()
endfunction()

chute_test(test_neighbour_list)
chute_test(test_scene)
chute_test(test_contact_law)
chute_test(test_lammps_data)
chute_test(test_conservation)
chute_test(test_flow)
chute_test(test_base_slip LABEL physics-long)
chute_test(test_restart)
