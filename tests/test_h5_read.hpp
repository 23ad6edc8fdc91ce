#pragma once
// Reads of the recorder's 1-D datasets with the HDF5 C API, for the
// end-to-end suites (an empty vector when the dataset is missing).
#include <hdf5.h>

#include <cstdint>
#include <string>
#include <vector>

namespace server_test {

// HDF5 reads of the recorder's 1-D datasets.
template <typename T>
std::vector<T> read_numbers(hid_t file, const char* path, hid_t type) {
  std::vector<T> v;
  const hid_t d = H5Dopen2(file, path, H5P_DEFAULT);
  if (d < 0) return v;
  const hid_t space = H5Dget_space(d);
  hsize_t n = 0;
  H5Sget_simple_extent_dims(space, &n, nullptr);
  v.resize(n);
  if (n > 0) H5Dread(d, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
  H5Sclose(space);
  H5Dclose(d);
  return v;
}

inline std::vector<std::int64_t> read_int64(hid_t file, const char* path) {
  return read_numbers<std::int64_t>(file, path, H5T_NATIVE_INT64);
}

inline std::vector<std::string> read_strings(hid_t file, const char* path) {
  std::vector<std::string> v;
  const hid_t d = H5Dopen2(file, path, H5P_DEFAULT);
  if (d < 0) return v;
  const hid_t space = H5Dget_space(d);
  hsize_t n = 0;
  H5Sget_simple_extent_dims(space, &n, nullptr);
  const hid_t type = H5Tcopy(H5T_C_S1);
  H5Tset_size(type, H5T_VARIABLE);
  H5Tset_cset(type, H5T_CSET_UTF8);  // as the recorder writes them
  std::vector<char*> raw(n, nullptr);
  if (n > 0 && H5Dread(d, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, raw.data()) >= 0) {
    for (char* s : raw) v.emplace_back(s ? s : "");
#if H5_VERSION_GE(1, 12, 0)
    H5Treclaim(type, space, H5P_DEFAULT, raw.data());
#else
    H5Dvlen_reclaim(type, space, H5P_DEFAULT, raw.data());
#endif
  }
  H5Tclose(type);
  H5Sclose(space);
  H5Dclose(d);
  return v;
}

// The same, opening the file at `path`.
template <typename T>
std::vector<T> read_numbers(const std::string& path, const char* dataset, hid_t type) {
  const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (file < 0) return {};
  std::vector<T> v = read_numbers<T>(file, dataset, type);
  H5Fclose(file);
  return v;
}

inline std::vector<std::int64_t> read_int64(const std::string& path, const char* dataset) {
  return read_numbers<std::int64_t>(path, dataset, H5T_NATIVE_INT64);
}

inline std::vector<double> read_doubles(const std::string& path, const char* dataset) {
  return read_numbers<double>(path, dataset, H5T_NATIVE_DOUBLE);
}

}  // namespace server_test
