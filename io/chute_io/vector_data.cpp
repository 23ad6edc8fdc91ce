#include "chute_io/vector_data.hpp"

#include "chute_files/hdf5_data.hpp"

namespace chute_io {

namespace h5 = chute_files::h5;

void write_vectors(hid_t location, const std::string& name, const std::vector<chute::Vec3>& values) {
  h5::write_raw(location, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, values.size(), 3, values.data());
}

std::vector<chute::Vec3> read_vectors(hid_t location, const std::string& name) {
  std::size_t rows = 0;
  const h5::Dataset dataset = h5::open_checked(location, name, H5T_NATIVE_DOUBLE, 3, rows);
  std::vector<chute::Vec3> values(rows);
  h5::read_raw(dataset, name, H5T_NATIVE_DOUBLE, rows, values.data());
  return values;
}

}  // namespace chute_io
