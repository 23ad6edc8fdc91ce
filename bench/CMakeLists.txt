# benchmarks
find_package(CLI11 REQUIRED CONFIG)

# Our half of the LAMMPS comparison; compare_lammps.sh runs both halves.
add_executable(chute-lammps-peer lammps_peer.cpp)
target_link_libraries(chute-lammps-peer PRIVATE chute_engine chute_warnings CLI11::CLI11)
find_package(fmt REQUIRED)

# Speed and memory per particle over system size.
add_executable(chute-bench chute_bench.cpp)
target_link_libraries(chute-bench PRIVATE chute_engine chute_warnings CLI11::CLI11 fmt::fmt)
