#pragma once
// What a scene will need, estimated from its specification before anything
// is built: the base's particles, the neighbour pairs, the bytes that
// Simulation::memory_bytes() will count, a depth profiler's bins and bytes,
// and a checkpoint's size. A server checks these against its limits before
// it accepts a run; tests/test_memory_estimate.cpp measures them against
// built scenes (the estimate must not fall short, nor exceed 2.5 times).
#include <cstdint>

#include "chute/depth_profile.hpp"
#include "chute/scene.hpp"

namespace chute {

struct MemoryEstimate {
  std::int64_t base_particles = 0;  // at most this many (the densest the base kind allows)
  std::int64_t pairs = 0;           // neighbour pairs of a dense pile
  std::int64_t simulation_bytes = 0;
  std::int64_t checkpoint_bytes = 0;  // one checkpoint file (the state and its contact histories)
};

// The specification must be valid (validate(spec)). `known_base_particles`
// (>= 0): the base of a saved state the run starts from, counted.
MemoryEstimate estimate_memory(const SceneSpec& spec, std::int64_t known_base_particles = -1);

struct ProfileEstimate {
  std::int64_t bins = 0;
  std::int64_t profiler_bytes = 0;  // the profiler's sums and the frame it returns
  std::int64_t frame_bytes = 0;     // one frame as a stream message (serialised)
};

// A profile of `profile` over a pile of `scene` (height 0: the profiler
// takes 1.5 x the pile's height + 5 d; here the pile's height is the one at
// phi = 0.5, looser than any pile the engine pours, so that the bins are
// not underestimated). The profile must be valid (validate(profile)).
ProfileEstimate estimate_profile(const ProfileSpec& profile, const SceneSpec& scene);

}  // namespace chute
