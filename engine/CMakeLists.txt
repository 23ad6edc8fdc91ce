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
if(OpenMP_CXX_FOUND)
  target_link_libraries(chute_engine PUBLIC OpenMP::OpenMP_CXX)
endif()
