find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)

add_executable(chute-run chute_run.cpp)
target_link_libraries(chute-run PRIVATE chute_engine chute_io chute_warnings CLI11::CLI11 fmt::fmt)
target_compile_definitions(chute-run PRIVATE CHUTE_VERSION="${PROJECT_VERSION}")
if(CHUTE_MPI)
  # Started by mpirun, chute-run shares its run among the ranks.
  target_link_libraries(chute-run PRIVATE chute_engine_mpi)
  target_compile_definitions(chute-run PRIVATE CHUTE_WITH_MPI)
endif()
