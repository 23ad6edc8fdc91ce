add_library(chute_engine
  chute/particles.cpp
  chute/cell_grid.cpp
  chute/neighbour_list.cpp
  chute/contact_forces.cpp
  chute/parameters.cpp
  chute/simulation.cpp
  chute/rough_base.cpp
  chute/scene.cpp
  chute/lammps_data.cpp
  chute/pile_summary.cpp
  chute/depth_profile.cpp
  chute/pile_measures.cpp
  chute/flow_state.cpp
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
