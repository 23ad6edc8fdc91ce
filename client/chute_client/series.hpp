#pragma once
// A chunked, extendible HDF5 dataset that grows by one row per append:
// one-dimensional (a value per row) or rows x columns, where a longer row
// widens the dataset and shorter rows are padded with the fill value (NaN
// for floating point). Built on chute_files' HDF5 handles.
#include <cstddef>
#include <string>

#include "chute_files/hdf5_handles.hpp"

namespace chute::client {

class Series {
 public:
  Series() = default;
  // `type` is used for the file and memory alike (copied). columns < 0: one
  // dimensional; >= 0: two dimensional starting that wide.
  Series(hid_t location, const std::string& name, hid_t type, int columns);
  // An existing series (as this class wrote it), to append to.
  static Series open(hid_t location, const std::string& name, hid_t type);

  // One row: one element (1-D) or `count` elements (2-D).
  void append(const void* row, std::size_t count = 1);
  std::size_t rows() const { return rows_; }
  // Element `column` of the last row, converted to `memory_type` (rows() > 0).
  void read_last(hid_t memory_type, void* value, std::size_t column = 0) const;
  hid_t id() const { return dataset_; }

 private:
  chute_files::h5::Dataset dataset_;
  chute_files::h5::Datatype type_;
  std::string name_;
  bool two_d_ = false;
  std::size_t rows_ = 0, columns_ = 0;
};

// The rows every dataset directly in `group` has: a row of a group is
// complete only when each of its datasets holds it. A writer killed inside
// an HDF5 flush can leave the newest row's extent on disk for some datasets
// and not others (HDF5 writes each dataset's shape separately), so readers
// take this many rows and a writer that appends trims the group to it first.
std::size_t complete_rows(hid_t group);
// Shortens every series of `group` to its complete rows.
void drop_incomplete_rows(hid_t group);

}  // namespace chute::client
