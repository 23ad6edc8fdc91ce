# Files, in two libraries:
# - chute_files: HDF5 handles and typed datasets and attributes, atomic text
#   files, CURVE key files, the file formats' names and the errors. Knows no physics, so that
#   the client records and inspects files without the engine. Its headers
#   include hdf5.h, and HDF5 is public.
# - chute_io: the engine's state in files: checkpoints, snapshot series,
#   state checksums and LAMMPS data files. HDF5 stays private here: its
#   public headers speak only chute types and std::string.
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(cppzmq REQUIRED)  # libzmq's Z85 decoding, for the key files

add_library(chute_files STATIC
  chute_files/hdf5_handles.cpp
  chute_files/hdf5_data.cpp
  chute_files/files.cpp
  chute_files/key_file.cpp
)
target_include_directories(chute_files PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(chute_files PUBLIC HDF5::HDF5 PRIVATE chute_warnings cppzmq)

add_library(chute_io STATIC
  chute_io/vector_data.cpp
  chute_io/checkpoint.cpp
  chute_io/snapshot.cpp
  chute_io/lammps_data.cpp
)
target_include_directories(chute_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(chute_io PUBLIC chute_engine chute_files PRIVATE chute_warnings)
