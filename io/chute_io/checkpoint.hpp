#pragma once
// Checkpoints: one HDF5 file holding everything the next step of a run reads
// (chute::SimulationState) plus what the service needs to rebuild the run's
// context (the scene, its seed, the random state). Restoring a checkpoint
// with chute::Simulation::restore continues the run bit for bit.
//
// File layout (version 1):
//   /                 attributes format = "chute-checkpoint", version = 1,
//                     step (int64), tilt_deg, scene_seed (uint64), random_state (uint64)
//   /scene            string: CheckpointInfo::scene_description
//   /box              attributes length_x, length_y
//   /parameters       attributes k_n, k_t, gamma_n, gamma_t, mu (the contact law),
//                     time_step, gravity, skin, max_overlap_fraction, max_impact_speed
//   /particles        attribute fixed_count (uint64); datasets position, velocity,
//                     angular_velocity, force, torque (n x 3), diameter, mass (n),
//                     id, image_x, image_y (n, int32), in the engine's storage order
//   /contacts         datasets id_first, id_second (m, int32),
//                     tangential_displacement (m x 3)
// Doubles are IEEE 64-bit little-endian, the bytes of the engine's memory.
#include <cstdint>
#include <string>

#include "chute/simulation.hpp"
#include "chute_files/file_formats.hpp"
#include "chute_io/errors.hpp"

namespace chute_io {

using chute_files::kCheckpointFormat;
using chute_files::kCheckpointVersion;

struct CheckpointInfo {
  std::string scene_description;  // free text (the service stores the scene as JSON); no NUL characters
  std::uint64_t scene_seed = 0;
  std::uint64_t random_state = 0;  // the engine's run draws no random numbers yet; the slot is kept
};

struct CheckpointContents {
  chute::SimulationState state;
  CheckpointInfo info;
};

// Writes to path + ".tmp", syncs it to disk and renames it over `path`: a
// crash leaves either the previous checkpoint or the new one, never half of
// one. Throws Error (naming the file) if anything fails, including a state
// that could not be read back (arrays of different lengths, non-finite values).
void write_checkpoint(const std::string& path, const chute::SimulationState& state,
                      const CheckpointInfo& info);

// Reads a checkpoint back exactly as written. Throws FormatError, naming the
// file and the problem, for a file that is not HDF5 or is truncated, another
// format, a newer version, a missing dataset or attribute, arrays of
// inconsistent lengths, or a non-finite value; Error if the file cannot be
// opened at all. Simulation::restore validates the physics on top of this.
CheckpointContents read_checkpoint(const std::string& path);
// Only the step of the state a checkpoint holds (cheap: one attribute).
std::int64_t read_checkpoint_step(const std::string& path);

}  // namespace chute_io
