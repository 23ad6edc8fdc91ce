#pragma once
// What a run measures after each step, for its stream, apart from the
// loop that steps it: the depth profile frames (with the range of tilts
// their window integrated with), the trace samples (with the tilt of their
// step), and the live flow state, judged by a FlowStateWindow over the
// traces' kinetic energy and mean v_x (docs/measures.md), with the windows
// it judged over.
#include <cstdint>
#include <optional>

#include "chute/depth_profile.hpp"
#include "chute/flow_state.hpp"
#include "chute/v1/run.pb.h"
#include "chute/v1/stream.pb.h"
#include "chute_scenefile/run_config.hpp"
#include "chuted/run_engine.hpp"

namespace chute::server {

// The live flow state and the windows it was judged over [tau].
struct FlowJudgement {
  v1::FlowState state = v1::FLOW_STATE_UNSPECIFIED;
  double window_tau = 0.0;        // the short window
  double trend_window_tau = 0.0;  // the long one the trend was fitted over
};

// What one step gave: the bodies of the stream messages it completes.
struct StepMeasures {
  std::optional<v1::ProfileFrame> profile;
  std::optional<v1::TraceSample> trace;
  std::optional<FlowJudgement> flow;  // when a short window was completed
};

class RunMeasurements {
 public:
  // For the run of `config` whose engine is `engine` (at its first step).
  RunMeasurements(const scenefile::RunConfig& config, RunEngine& engine);

  // After `engine` has integrated a step.
  StepMeasures after_step(RunEngine& engine);

 private:
  FlowStateWindow flow_window_;
  double flow_window_tau_;  // the short window's length
  // The tilts the steps of the profile frame being gathered integrated with.
  double window_tilt_low_, window_tilt_high_;
};

}  // namespace chute::server
