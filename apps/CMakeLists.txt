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

if(CHUTE_MPI)
  # A chuted run on K ranks: chuted starts it with mpirun and drives it over the rank link.
  add_executable(chute-ranks chute_ranks.cpp)
  target_link_libraries(chute-ranks PRIVATE chute_engine_mpi chute_io chute_rank_link chute_warnings CLI11::CLI11)
endif()
