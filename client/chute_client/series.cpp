#include "chute_client/series.hpp"

#include <algorithm>
#include <limits>

#include "chute_files/errors.hpp"

namespace chute::client {

namespace h5 = chute_files::h5;

Series::Series(hid_t location, const std::string& name, hid_t type, int columns)
    : type_(H5Tcopy(type), "cannot copy the type of " + name), name_(name), two_d_(columns >= 0) {
  columns_ = two_d_ ? static_cast<std::size_t>(columns) : 0;
  const hsize_t dims[2] = {0, columns_};
  const hsize_t max_dims[2] = {H5S_UNLIMITED, H5S_UNLIMITED};
  const h5::Dataspace space(H5Screate_simple(two_d_ ? 2 : 1, dims, max_dims),
                            "cannot make the shape of " + name);
  const h5::PropertyList create(H5Pcreate(H5P_DATASET_CREATE), "cannot make the properties of " + name);
  const hsize_t chunk[2] = {two_d_ ? hsize_t{16} : hsize_t{512}, std::max<hsize_t>(columns_, 64)};
  h5::check(H5Pset_chunk(create, two_d_ ? 2 : 1, chunk), "cannot chunk " + name);
  if (H5Tget_class(type) == H5T_FLOAT) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    h5::check(H5Pset_fill_value(create, H5T_NATIVE_DOUBLE, &nan), "cannot set the fill value of " + name);
  }
  dataset_ = h5::Dataset(H5Dcreate2(location, name.c_str(), type_, space, H5P_DEFAULT, create, H5P_DEFAULT),
                         "cannot create dataset " + name);
}

Series Series::open(hid_t location, const std::string& name, hid_t type) {
  Series s;
  s.name_ = name;
  s.type_ = h5::Datatype(H5Tcopy(type), "cannot copy the type of " + name);
  s.dataset_ = h5::Dataset(H5Dopen2(location, name.c_str(), H5P_DEFAULT), "cannot open dataset " + name);
  const h5::Dataspace space(H5Dget_space(s.dataset_), "cannot get the shape of " + name);
  hsize_t dims[2] = {0, 0};
  const int rank = H5Sget_simple_extent_dims(space, dims, nullptr);
  if (rank != 1 && rank != 2)
    throw chute_files::Error(name + ": not a series (rank " + std::to_string(rank) + ")");
  s.two_d_ = rank == 2;
  s.rows_ = dims[0];
  s.columns_ = s.two_d_ ? dims[1] : 0;
  return s;
}

void Series::read_last(hid_t memory_type, void* value, std::size_t column) const {
  const h5::Dataspace file_space(H5Dget_space(dataset_), "cannot get the shape of " + name_);
  const hsize_t start[2] = {rows_ - 1, column};
  const hsize_t counts[2] = {1, 1};
  h5::check(H5Sselect_hyperslab(file_space, H5S_SELECT_SET, start, nullptr, counts, nullptr),
            "cannot select the last row of " + name_);
  const hsize_t one[1] = {1};
  const h5::Dataspace memory_space(H5Screate_simple(1, one, nullptr), "cannot shape a value of " + name_);
  h5::check(H5Dread(dataset_, memory_type, memory_space, file_space, H5P_DEFAULT, value),
            "cannot read " + name_);
}

namespace {

// Calls `visit(dataset, dims)` for each dataset directly in `group` that is
// a series (rank 1 or 2).
template <class Visit>
void for_each_series(hid_t group, Visit&& visit) {
  H5G_info_t info;
  h5::check(H5Gget_info(group, &info), "cannot list a group of the recording");
  for (hsize_t i = 0; i < info.nlinks; ++i) {
    H5O_info_t object;
    h5::check(
        H5Oget_info_by_idx2(group, ".", H5_INDEX_NAME, H5_ITER_INC, i, &object, H5O_INFO_BASIC, H5P_DEFAULT),
        "cannot read an object of the recording");
    if (object.type != H5O_TYPE_DATASET) continue;
    const h5::Dataset d(H5Oopen_by_idx(group, ".", H5_INDEX_NAME, H5_ITER_INC, i, H5P_DEFAULT),
                        "cannot open a dataset of the recording");
    const h5::Dataspace space(H5Dget_space(d), "cannot read the shape of a dataset of the recording");
    const int rank = H5Sget_simple_extent_ndims(space);
    if (rank != 1 && rank != 2) continue;  // a scalar is no series
    hsize_t dims[2] = {0, 0};
    H5Sget_simple_extent_dims(space, dims, nullptr);
    visit(d, dims);
  }
}

}  // namespace

std::size_t complete_rows(hid_t group) {
  std::size_t complete = std::numeric_limits<std::size_t>::max();
  for_each_series(group,
                  [&](hid_t, const hsize_t* dims) { complete = std::min<std::size_t>(complete, dims[0]); });
  return complete == std::numeric_limits<std::size_t>::max() ? 0 : complete;
}

void drop_incomplete_rows(hid_t group) {
  const std::size_t complete = complete_rows(group);
  for_each_series(group, [&](hid_t d, hsize_t* dims) {
    if (dims[0] == complete) return;
    dims[0] = complete;
    h5::check(H5Dset_extent(d, dims), "cannot shorten a dataset of the recording");
  });
}

void Series::append(const void* row, std::size_t count) {
  if (!two_d_) count = 1;
  columns_ = two_d_ ? std::max(columns_, count) : 0;
  const hsize_t extent[2] = {rows_ + 1, columns_};
  h5::check(H5Dset_extent(dataset_, extent), "cannot extend " + name_);
  const h5::Dataspace file_space(H5Dget_space(dataset_), "cannot get the shape of " + name_);
  const hsize_t start[2] = {rows_, 0};
  const hsize_t counts[2] = {1, count};
  if (count > 0) {
    h5::check(H5Sselect_hyperslab(file_space, H5S_SELECT_SET, start, nullptr, counts, nullptr),
              "cannot select the new row of " + name_);
    const hsize_t memory_dims[1] = {count};
    const h5::Dataspace memory_space(H5Screate_simple(1, memory_dims, nullptr),
                                     "cannot shape a row of " + name_);
    h5::check(H5Dwrite(dataset_, type_, memory_space, file_space, H5P_DEFAULT, row), "cannot write " + name_);
  }
  ++rows_;
}

}  // namespace chute::client
