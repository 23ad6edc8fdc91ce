#pragma once
// What a run will need before it is built (the engine's estimate_memory and
// estimate_profile, and the stream's copies of a frame), and the server's
// memory and disk limits it must fit.
#include <cstdint>
#include <optional>
#include <string>

#include "chute_scenefile/run_config.hpp"

namespace chute::server {

struct RunNeeds {
  std::int64_t simulation_bytes = 0;  // particles, pairs, histories, cell grids
  std::int64_t profile_bytes = 0;     // the profiler's sums and the frame it hands out
  std::int64_t stream_bytes = 0;      // a frame's copies on its way out (see admission.cpp)
  std::int64_t checkpoint_bytes = 0;  // one checkpoint file
  // A run on MPI processes (Scene.processes > 1): each rank's particles
  // and pairs, its domain's and its ghosts' (all on this host unless
  // --mpirun-args sends them elsewhere); chuted holds the whole state while
  // it prepares the run and a copy of it in each profile sample.
  std::int64_t processes = 1;
  std::int64_t rank_simulation_bytes = 0;
  // While a checkpoint is written its state is copied, made into a file in
  // memory, and that file's bytes copied out to be written (chute_io's
  // write_checkpoint): three checkpoints' worth at the peak.
  static constexpr std::int64_t kCheckpointCopies = 3;
  std::int64_t memory_bytes() const {
    return simulation_bytes + (processes > 1 ? processes * rank_simulation_bytes : 0) + profile_bytes +
           stream_bytes + kCheckpointCopies * checkpoint_bytes;
  }
  // The Scene field that most of the memory comes from: start_run.scene.pile_count
  // or start_run.scene.profile.bin_width.
  std::string dominant_field() const;
  // "1.2 GB: particles and pairs 1.1 GB, profile 3 MB, stream 5 MB, checkpoint copies 240 MB"
  std::string breakdown() const;
};

// `base_particles` (>= 0): counted in the saved state a run starts from.
RunNeeds estimate_needs(const scenefile::RunConfig& config, std::int64_t base_particles = -1);

// Why a run whose checkpoints take `needs.checkpoint_bytes` cannot be written
// in `run_dir`: two must fit while one replaces the other. Nothing when they fit
// (or the free space cannot be read).
std::optional<std::string> disk_refusal(const RunNeeds& needs, const std::string& run_dir);

// Bytes in powers of 1000, two or three figures ("512 kB", "1.5 GB").
std::string format_bytes(std::int64_t bytes);

// The machine's physical memory in bytes (0 when it cannot be read).
std::int64_t physical_memory_bytes();
// The bytes free to an unprivileged writer on the file system of `path`
// (-1 when it cannot be read).
std::int64_t free_disk_bytes(const std::string& path);

}  // namespace chute::server
