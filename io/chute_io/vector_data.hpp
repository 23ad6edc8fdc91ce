#pragma once
// Arrays of the engine's 3-vectors as rows x 3 HDF5 datasets, for
// checkpoints and snapshots. Eigen's Vector3d is three contiguous doubles
// without padding, so an array is written as it lies in memory.
#include <string>
#include <vector>

#include "chute/vec3.hpp"
#include "chute_files/hdf5_handles.hpp"

namespace chute_io {

static_assert(sizeof(chute::Vec3) == 3 * sizeof(double));
void write_vectors(hid_t location, const std::string& name, const std::vector<chute::Vec3>& values);
// Refuses a dataset that is not n x 3 doubles (chute_files::h5::open_checked).
std::vector<chute::Vec3> read_vectors(hid_t location, const std::string& name);

}  // namespace chute_io
