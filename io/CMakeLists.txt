# Durable state: checkpoints and snapshot series in HDF5 (C API). HDF5 stays
# private: the public headers speak only chute types and std::string, so
# users of chute_io need no HDF5 include path. The internal helper headers
# (hdf5_handles.hpp, hdf5_data.hpp) include hdf5.h; whoever includes them
# (the tests do) links HDF5 itself.
find_package(HDF5 REQUIRED COMPONENTS C)

add_library(chute_io STATIC
  chute_io/hdf5_handles.cpp
  chute_io/hdf5_data.cpp
  chute_io/files.cpp
  chute_io/checkpoint.cpp
  chute_io/snapshot.cpp
  chute_io/state_checksum.cpp
)
target_include_directories(chute_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(chute_io PUBLIC chute_engine PRIVATE HDF5::HDF5 chute_warnings)
