#pragma once
// A run from a saved state: a fork of another run of this server (its
// latest checkpoint at or before a step), a checkpoint file or a LAMMPS data
// file. Finds the state, works out the new run's scene (the fields that
// define the particles, the base and the box come from the state; the tilt,
// the law, the time step and the measurements may change) and refuses, with
// the field named, a scene that would contradict the state. A run in another
// time step than its state's counts its steps in its own time step from the
// state's time (its origin names the renumbered step and state).
#include <string>

#include "chute/simulation.hpp"
#include "chute/v1/commands.pb.h"
#include "chute/v1/run.pb.h"
#include "chute_scenefile/run_config.hpp"

namespace chute::server {

struct OriginError {
  std::string field, reason;
};

struct StartingState {
  scenefile::RunConfig config;  // the new run's, validated
  SimulationState state;        // as saved: the run applies its own parameters and tilt
  v1::RunOrigin origin;
};

// `requested`: the StartRun's scene converted (unused for a fork, whose
// scene is the source's with the StartRun's fields on top). Throws OriginError.
StartingState starting_state(const std::string& run_dir, const v1::StartRun& start,
                             const scenefile::RunConfig& requested);

}  // namespace chute::server
