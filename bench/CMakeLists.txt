# benchmarks
find_package(CLI11 REQUIRED CONFIG)

# Our half of the LAMMPS comparison; compare_lammps.sh runs both halves.
add_executable(chute-lammps-peer lammps_peer.cpp)
target_link_libraries(chute-lammps-peer PRIVATE chute_engine chute_io chute_warnings CLI11::CLI11)
find_package(fmt REQUIRED)
# The same half as K MPI ranks (compare_lammps.sh --ours-ranks K).
if(CHUTE_MPI)
  add_executable(chute-mpi-peer mpi_peer.cpp)
  target_link_libraries(chute-mpi-peer PRIVATE chute_engine_mpi chute_io chute_warnings CLI11::CLI11)
endif()

# Speed and memory per particle over system size.
add_executable(chute-bench chute_bench.cpp)
target_link_libraries(chute-bench PRIVATE chute_engine chute_warnings CLI11::CLI11 fmt::fmt)

# What each time step and stiffness costs in accuracy and gains in speed
# (docs/speed-accuracy.md; bench/trade_study_report.py makes the report).
find_package(OpenMP REQUIRED)
add_executable(chute-trade-study trade_study.cpp)
target_link_libraries(chute-trade-study PRIVATE chute_engine chute_warnings CLI11::CLI11 fmt::fmt OpenMP::OpenMP_CXX)

# What each piece of physics and measurement costs (BENCHMARKS.md).
add_executable(chute-physics-costs physics_costs.cpp)
target_link_libraries(chute-physics-costs PRIVATE chute_engine chute_warnings CLI11::CLI11 fmt::fmt)

# Where a step's time goes, pass by pass, at each preset (BENCHMARKS.md).
add_executable(chute-step-account step_account.cpp)
target_link_libraries(chute-step-account PRIVATE chute_engine chute_io chute_warnings CLI11::CLI11 fmt::fmt
  OpenMP::OpenMP_CXX)

# What two threads pay to work together: a region, a barrier, a cache line's round trip (BENCHMARKS.md).
add_executable(chute-thread-costs thread_costs.cpp)
target_link_libraries(chute-thread-costs PRIVATE chute_warnings CLI11::CLI11 fmt::fmt OpenMP::OpenMP_CXX)

# One depth-profile sample's wall time by thread count (BENCHMARKS.md).
add_executable(chute-profile-cost profile_cost.cpp)
target_link_libraries(chute-profile-cost PRIVATE chute_engine chute_io chute_warnings CLI11::CLI11 fmt::fmt
  OpenMP::OpenMP_CXX)
