#pragma once
// What a depth profile reads of a pile at one step, apart from the engine
// that holds it: its particles and the force of every touching pair, in
// the order of the ids. A run shared among MPI ranks gathers one on a rank
// (chute::mpi::DomainSimulation::pile_sample); the profiler
// (depth_profile.hpp) sums over it in that order with the arithmetic it
// uses on a chute::Simulation in place, so that a profile does not depend
// on which engine, how many ranks or what storage order made it.
#include <cstdint>
#include <vector>

#include "chute/box.hpp"
#include "chute/particles.hpp"
#include "chute/vec3.hpp"

namespace chute {

// A touching pair by the storage indices of its particles in the sample,
// first the one of lower id, with the contact force on that one.
struct TouchingPair {
  std::uint32_t first = 0;
  std::uint32_t second = 0;
  Vec3 force_on_first = Vec3::Zero();
};

struct PileSample {
  std::int64_t step = 0;
  double time = 0.0;
  double base_surface = 0.0;
  PeriodicBox box;
  Particles particles;                   // fixed and mobile; any storage order
  std::vector<std::size_t> index_by_id;  // particles.index_by_id()
  std::vector<TouchingPair> contacts;    // sorted by (id of first, id of second)
};

}  // namespace chute
