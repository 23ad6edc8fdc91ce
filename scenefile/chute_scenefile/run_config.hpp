#pragma once
// The one place where chute.v1.Scene meets the engine's structs (a Scene
// from a file or a StartRun is converted here and nowhere else).
#include <cstdint>

#include "chute/accuracy.hpp"
#include "chute/depth_profile.hpp"
#include "chute/flow_state.hpp"
#include "chute/scene.hpp"
#include "chute/v1/scene.pb.h"

namespace chute::scenefile {

// Everything that defines a run besides its commands.
struct RunConfig {
  SceneSpec scene;
  ProfileSpec profile;
  FlowCriteria flow;
  std::int64_t trace_interval = 100;  // steps between energy-trace samples (the profile's default S)
  // Steps between checkpoints (10 tau at the paper's dt); 0: on command only.
  std::int64_t checkpoint_interval = 100000;
  // Steps between snapshots of every particle (a series ParaView opens); 0: none.
  std::int64_t snapshot_interval = 0;
  // MPI processes the run is shared among (1: none, the engine in-process).
  std::int64_t processes = 1;
  // The preset the engine's k_n, time step and skin came from (fields given
  // explicitly may have overridden it since).
  Accuracy accuracy = Accuracy::paper;
};

// The most MPI processes a run may ask for.
inline constexpr std::int64_t kMaxProcesses = 4096;

// The run a Scene asks for: the engine's defaults, then the named preset,
// then the accuracy preset, then every field the Scene sets. Validated by the engine's own checks;
// a SceneError names the Scene field.
RunConfig to_run_config(const v1::Scene& scene);
SceneSpec to_scene_spec(const v1::Scene& scene);

// Every field set and no preset, so that a run directory can store the
// complete scene: to_run_config(to_proto(c)) reproduces c.
v1::Scene to_proto(const RunConfig& config);

// The engine's checks and this library's own (intervals, settling
// threshold), with errors naming the Scene field.
void validate(const RunConfig& config);

}  // namespace chute::scenefile
