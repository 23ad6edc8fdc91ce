add_library(chute_engine
  chute/particles.cpp
  chute/cell_grid.cpp
  chute/neighbour_list.cpp
  chute/list_validity.cpp
  chute/contact_law.cpp
  chute/contact_forces.cpp
  chute/parameters.cpp
  chute/accuracy.cpp
  chute/simulation.cpp
  chute/rough_base.cpp
  chute/scene.cpp
  chute/pile_summary.cpp
  chute/depth_profile.cpp
  chute/pile_measures.cpp
  chute/flow_state.cpp
  chute/memory_estimate.cpp
  chute/state_checksum.cpp
)
target_include_directories(chute_engine PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(chute_engine PUBLIC Eigen3::Eigen PRIVATE chute_warnings)
# No fused multiply-adds: the vectorised contact pass (one clone per
# instruction set, contact_forces.cpp) must round exactly as the scalar law,
# so that results do not depend on the instruction set or on how the pairs
# are split among threads. No trapping maths: the pass computes both sides of
# a selection, and the compiler may then evaluate them unconditionally (this
# changes no value; the engine never reads floating-point exception flags).
target_compile_options(chute_engine PRIVATE -ffp-contract=off -fno-trapping-math)
if(OpenMP_CXX_FOUND)
  target_link_libraries(chute_engine PUBLIC OpenMP::OpenMP_CXX)
endif()
# GCC's generic tuning loads the contact loop's indexed operands one by one
# and packs them; with gathers the AVX-512 clone runs the seed's scene 13 %
# faster on this project's machine (BENCHMARKS.md). Gathers are slow on CPUs
# with the GDS microcode mitigation (Skylake-SP to Ice Lake), where turning
# this off may be faster. Either way the values loaded, and so the bits, are
# the same.
option(CHUTE_VECTOR_GATHERS "Let the AVX-512 contact loop use gather instructions" ON)
include(CheckCXXCompilerFlag)
check_cxx_compiler_flag(-mtune-ctrl=use_gather CHUTE_HAS_TUNE_CTRL_GATHER)
if(CHUTE_VECTOR_GATHERS AND CHUTE_HAS_TUNE_CTRL_GATHER)
  set_source_files_properties(chute/contact_forces.cpp PROPERTIES COMPILE_OPTIONS -mtune-ctrl=use_gather)
endif()

# How a box is shared among MPI ranks: plain C++, also for chuted's admission.
add_library(chute_domain_grid chute_mpi/domain_grid.cpp)
target_include_directories(chute_domain_grid PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(chute_domain_grid PUBLIC chute_engine PRIVATE chute_warnings)

# A run shared among MPI ranks by domains, with the one-process bits
# (chute_mpi/domain_simulation.hpp). The C API only.
if(CHUTE_MPI)
  add_library(chute_engine_mpi
    chute_mpi/domain_simulation.cpp
  )
  target_include_directories(chute_engine_mpi PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(chute_engine_mpi PUBLIC OMPI_SKIP_MPICXX MPICH_SKIP_MPICXX)
  target_link_libraries(chute_engine_mpi PUBLIC chute_engine chute_domain_grid MPI::MPI_C PRIVATE chute_warnings)
endif()
