#pragma once
// What a recording says of itself: `units` and `description` attributes on
// every dataset (units of d, m, g and tau), and on the root the format, its
// version, the project's version and the creation time, so that the file
// alone says what /profiles/temperature_x is and in what.
#include <hdf5.h>

#include <string>

#include "chute_files/file_formats.hpp"

namespace chute::client {

using chute_files::kRecordingFormat;
using chute_files::kRecordingVersion;

// The units and description of a recorder's dataset, by its path below the
// root ("profiles/velocity_x"); empty units for one this table does not know.
struct DatasetMeaning {
  std::string units, description;
};
DatasetMeaning meaning_of(const std::string& path);

// Writes the attributes on every dataset of `file` and on its root.
void describe_recording(hid_t file, const std::string& project_version);

}  // namespace chute::client
