#pragma once
// The root `format` attribute of each kind of HDF5 file the project writes,
// and the newest version of each, so that a reader (chutectl inspect) tells
// them apart without linking the library that writes them.
#include <cstdint>

namespace chute_files {

inline constexpr const char* kCheckpointFormat = "chute-checkpoint";
inline constexpr std::int64_t kCheckpointVersion = 1;
inline constexpr const char* kSnapshotFormat = "chute-snapshots";
inline constexpr std::int64_t kSnapshotVersion = 1;
inline constexpr const char* kRecordingFormat = "chute-recording";
inline constexpr std::int64_t kRecordingVersion =
    2;  // 2: units and descriptions, request_id, server_instance

}  // namespace chute_files
