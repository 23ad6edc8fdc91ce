#pragma once
// Typed datasets and attributes on top of the handles, shared by checkpoints,
// snapshots and recordings. Writers store each C++ type as the little-endian HDF5 type
// of the same size (on x86 exactly the bytes in memory, so doubles round-trip
// bit for bit); readers accept only a dataset whose type converts to the
// expected one without loss (same class, size and sign), so a float32 or
// int64 dataset is refused instead of being rounded or clamped on the way in.
//
// Names are paths relative to the location (or absolute from the root) and
// appear in the error messages, so a message says which dataset was wrong.
#include <cstdint>
#include <string>
#include <vector>

#include "chute_files/hdf5_handles.hpp"

namespace chute_files::h5 {

template <class T>
struct TypeOf;
template <>
struct TypeOf<double> {
  static hid_t file() { return H5T_IEEE_F64LE; }
  static hid_t memory() { return H5T_NATIVE_DOUBLE; }
};
template <>
struct TypeOf<std::int32_t> {
  static hid_t file() { return H5T_STD_I32LE; }
  static hid_t memory() { return H5T_NATIVE_INT32; }
};
template <>
struct TypeOf<std::int64_t> {
  static hid_t file() { return H5T_STD_I64LE; }
  static hid_t memory() { return H5T_NATIVE_INT64; }
};
template <>
struct TypeOf<std::uint64_t> {
  static hid_t file() { return H5T_STD_U64LE; }
  static hid_t memory() { return H5T_NATIVE_UINT64; }
};
template <>
struct TypeOf<std::uint8_t> {
  static hid_t file() { return H5T_STD_U8LE; }
  static hid_t memory() { return H5T_NATIVE_UINT8; }
};

// Untyped workers. `columns` is 0 for a one-dimensional dataset of `rows`
// elements, else the second dimension of a rows x columns dataset.
void write_raw(hid_t location, const std::string& name, hid_t file_type, hid_t memory_type, std::size_t rows,
               std::size_t columns, const void* data);
// Opens `name`, checks its type against `memory_type` and its rank and second
// dimension against `columns`; returns the dataset and its number of rows.
Dataset open_checked(hid_t location, const std::string& name, hid_t memory_type, std::size_t columns,
                     std::size_t& rows);
void read_raw(const Dataset& dataset, const std::string& name, hid_t memory_type, std::size_t rows,
              void* data);

void write_attribute_raw(hid_t object, const std::string& name, hid_t file_type, hid_t memory_type,
                         const void* value);
void read_attribute_raw(hid_t object, const std::string& name, hid_t memory_type, void* value);

template <class T>
void write_array(hid_t location, const std::string& name, const std::vector<T>& values) {
  write_raw(location, name, TypeOf<T>::file(), TypeOf<T>::memory(), values.size(), 0, values.data());
}
template <class T>
std::vector<T> read_array(hid_t location, const std::string& name) {
  std::size_t rows = 0;
  const Dataset dataset = open_checked(location, name, TypeOf<T>::memory(), 0, rows);
  std::vector<T> values(rows);
  read_raw(dataset, name, TypeOf<T>::memory(), rows, values.data());
  return values;
}

// Scalar attributes.
template <class T>
void write_attribute(hid_t object, const std::string& name, T value) {
  write_attribute_raw(object, name, TypeOf<T>::file(), TypeOf<T>::memory(), &value);
}
template <class T>
T read_attribute(hid_t object, const std::string& name) {
  T value{};
  read_attribute_raw(object, name, TypeOf<T>::memory(), &value);
  return value;
}

// Text: fixed-length, NUL-padded HDF5 strings (h5dump and h5py show them as
// text). Reading also accepts variable-length strings, which other tools
// write. Text with a NUL character inside is refused on writing.
void write_string_attribute(hid_t object, const std::string& name, const std::string& value);
std::string read_string_attribute(hid_t object, const std::string& name);
void write_string_dataset(hid_t location, const std::string& name, const std::string& value);
std::string read_string_dataset(hid_t location, const std::string& name);

// The `units` and `description` attributes of a dataset, so that a file
// alone says what its arrays are (units of d, m, g and tau).
void describe(hid_t location, const std::string& dataset, const std::string& units,
              const std::string& description);

}  // namespace chute_files::h5
