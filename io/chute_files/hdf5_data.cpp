#include "chute_files/hdf5_data.hpp"

#include <algorithm>
#include <functional>

#include "chute_files/errors.hpp"

namespace chute_files::h5 {

namespace {
std::string describe(hid_t type) {
  const std::string bytes = std::to_string(H5Tget_size(type)) + "-byte ";
  switch (H5Tget_class(type)) {
    case H5T_INTEGER:
      return bytes + (H5Tget_sign(type) == H5T_SGN_NONE ? "unsigned integer" : "signed integer");
    case H5T_FLOAT:
      return bytes + "float";
    case H5T_STRING:
      return "string";
    case H5T_COMPOUND:
      return "compound";
    default:
      return "type of another class";
  }
}

// The stored type must be the expected one up to byte order: anything else
// would be converted, and conversion rounds (float) or clamps (integers).
void check_type(hid_t stored, hid_t expected, const std::string& name) {
  const Datatype native(H5Tget_native_type(stored, H5T_DIR_ASCEND), "cannot inspect the type of " + name);
  if (H5Tequal(native, expected) <= 0)
    throw Error(name + " holds " + describe(stored) + " values, expected " + describe(expected));
}

// A scalar, or a simple dataspace of one element (as some tools write).
void check_single(hid_t space, const std::string& name) {
  if (H5Sget_simple_extent_npoints(space) != 1) throw Error(name + " is not a single value");
}

Datatype string_type(std::size_t length, const std::string& name) {
  Datatype type(H5Tcopy(H5T_C_S1), "cannot make a string type for " + name);
  check(H5Tset_size(type, std::max<std::size_t>(length, 1)), "cannot size the string type of " + name);
  check(H5Tset_strpad(type, H5T_STR_NULLPAD), "cannot set the padding of " + name);
  check(H5Tset_cset(type, H5T_CSET_UTF8), "cannot set the character set of " + name);
  return type;
}

void check_text(const std::string& value, const std::string& name) {
  if (value.find('\0') != std::string::npos)
    throw Error(name + ": text with a NUL character cannot be stored");
}

// Reads a string of type `stored` with `read(memory_type, buffer)`.
std::string read_string(hid_t stored, hid_t space, const std::string& name,
                        const std::function<herr_t(hid_t, void*)>& read) {
  if (H5Tget_class(stored) != H5T_STRING)
    throw Error(name + " holds " + describe(stored) + ", expected a string");
  check_single(space, name);
  const Datatype memory(H5Tcopy(stored), "cannot copy the string type of " + name);
  if (H5Tis_variable_str(stored) > 0) {
    char* text = nullptr;
    check(read(memory, &text), "cannot read " + name);
    std::string value = text ? text : "";
    H5free_memory(text);
    return value;
  }
  std::string value(H5Tget_size(stored), '\0');
  check(read(memory, value.data()), "cannot read " + name);
  value.resize(std::min(value.size(), value.find('\0')));  // the padding (or terminator) goes
  return value;
}
}  // namespace

void write_raw(hid_t location, const std::string& name, hid_t file_type, hid_t memory_type, std::size_t rows,
               std::size_t columns, const void* data) {
  const hsize_t dims[2] = {rows, columns};
  const Dataspace space(H5Screate_simple(columns == 0 ? 1 : 2, dims, nullptr),
                        "cannot make the shape of " + name);
  const Dataset dataset(
      H5Dcreate2(location, name.c_str(), file_type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
      "cannot create dataset " + name);
  // HDF5 wants a buffer even for no elements; an empty vector may have none.
  if (rows * std::max<std::size_t>(columns, 1) == 0) return;
  check(H5Dwrite(dataset, memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), "cannot write dataset " + name);
}

Dataset open_checked(hid_t location, const std::string& name, hid_t memory_type, std::size_t columns,
                     std::size_t& rows) {
  if (!exists(location, name)) throw Error("missing dataset " + name);
  Dataset dataset(H5Dopen2(location, name.c_str(), H5P_DEFAULT), "cannot open dataset " + name);
  const Datatype stored(H5Dget_type(dataset), "cannot read the type of " + name);
  check_type(stored, memory_type, name);
  const Dataspace space(H5Dget_space(dataset), "cannot read the shape of " + name);
  const int rank = H5Sget_simple_extent_ndims(space);
  const int expected_rank = columns == 0 ? 1 : 2;
  hsize_t dims[2] = {0, 0};
  if (rank != expected_rank || H5Sget_simple_extent_dims(space, dims, nullptr) < 0 ||
      (columns != 0 && dims[1] != columns))
    throw Error(name + " has the wrong shape: expected " +
                (columns == 0 ? std::string("n") : "n x " + std::to_string(columns)));
  rows = dims[0];
  // A contiguous dataset created but never written (a writer that died
  // between the two) reads as fill values; refuse it instead. Compressed
  // (chunked) storage is smaller than the data, so only contiguous is checked.
  const PropertyList create(H5Dget_create_plist(dataset), "cannot read the layout of " + name);
  const hsize_t bytes = rows * std::max<hsize_t>(columns, 1) * H5Tget_size(memory_type);
  if (H5Pget_layout(create) == H5D_CONTIGUOUS && H5Dget_storage_size(dataset) != bytes)
    throw Error(name + " has " + std::to_string(H5Dget_storage_size(dataset)) + " bytes stored of the " +
                std::to_string(bytes) + " its shape needs");
  return dataset;
}

void read_raw(const Dataset& dataset, const std::string& name, hid_t memory_type, std::size_t rows,
              void* data) {
  if (rows == 0) return;
  check(H5Dread(dataset, memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), "cannot read dataset " + name);
}

void write_attribute_raw(hid_t object, const std::string& name, hid_t file_type, hid_t memory_type,
                         const void* value) {
  const Dataspace space(H5Screate(H5S_SCALAR), "cannot make the shape of attribute " + name);
  const Attribute attribute(H5Acreate2(object, name.c_str(), file_type, space, H5P_DEFAULT, H5P_DEFAULT),
                            "cannot create attribute " + name);
  check(H5Awrite(attribute, memory_type, value), "cannot write attribute " + name);
}

namespace {
Attribute open_attribute(hid_t object, const std::string& name) {
  const htri_t found = H5Aexists(object, name.c_str());
  if (found < 0) fail("cannot look up attribute " + name);
  if (found == 0) throw Error("missing attribute " + name);
  return Attribute(H5Aopen(object, name.c_str(), H5P_DEFAULT), "cannot open attribute " + name);
}
}  // namespace

void read_attribute_raw(hid_t object, const std::string& name, hid_t memory_type, void* value) {
  const Attribute attribute = open_attribute(object, name);
  const Datatype stored(H5Aget_type(attribute), "cannot read the type of attribute " + name);
  check_type(stored, memory_type, "attribute " + name);
  const Dataspace space(H5Aget_space(attribute), "cannot read the shape of attribute " + name);
  check_single(space, "attribute " + name);
  check(H5Aread(attribute, memory_type, value), "cannot read attribute " + name);
}

void write_string_attribute(hid_t object, const std::string& name, const std::string& value) {
  check_text(value, "attribute " + name);
  const Datatype type = string_type(value.size(), "attribute " + name);
  const Dataspace space(H5Screate(H5S_SCALAR), "cannot make the shape of attribute " + name);
  const Attribute attribute(H5Acreate2(object, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT),
                            "cannot create attribute " + name);
  std::string padded = value;
  padded.resize(std::max<std::size_t>(value.size(), 1), '\0');
  check(H5Awrite(attribute, type, padded.data()), "cannot write attribute " + name);
}

void describe(hid_t location, const std::string& dataset, const std::string& units,
              const std::string& description) {
  const Dataset d(H5Dopen2(location, dataset.c_str(), H5P_DEFAULT), "cannot open dataset " + dataset);
  write_string_attribute(d, "units", units);
  write_string_attribute(d, "description", description);
}

std::string read_string_attribute(hid_t object, const std::string& name) {
  const Attribute attribute = open_attribute(object, name);
  const Datatype stored(H5Aget_type(attribute), "cannot read the type of attribute " + name);
  const Dataspace space(H5Aget_space(attribute), "cannot read the shape of attribute " + name);
  return read_string(stored, space, "attribute " + name,
                     [&](hid_t memory, void* buffer) { return H5Aread(attribute, memory, buffer); });
}

void write_string_dataset(hid_t location, const std::string& name, const std::string& value) {
  check_text(value, name);
  const Datatype type = string_type(value.size(), name);
  const Dataspace space(H5Screate(H5S_SCALAR), "cannot make the shape of " + name);
  const Dataset dataset(
      H5Dcreate2(location, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
      "cannot create dataset " + name);
  std::string padded = value;
  padded.resize(std::max<std::size_t>(value.size(), 1), '\0');
  check(H5Dwrite(dataset, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, padded.data()),
        "cannot write dataset " + name);
}

std::string read_string_dataset(hid_t location, const std::string& name) {
  if (!exists(location, name)) throw Error("missing dataset " + name);
  const Dataset dataset(H5Dopen2(location, name.c_str(), H5P_DEFAULT), "cannot open dataset " + name);
  const Datatype stored(H5Dget_type(dataset), "cannot read the type of " + name);
  const Dataspace space(H5Dget_space(dataset), "cannot read the shape of " + name);
  return read_string(stored, space, name, [&](hid_t memory, void* buffer) {
    return H5Dread(dataset, memory, H5S_ALL, H5S_ALL, H5P_DEFAULT, buffer);
  });
}

}  // namespace chute_files::h5
