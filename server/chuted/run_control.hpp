#pragma once
// A run's control state: tilt (step change or ramp), paused, stopped, end
// step, hold. A pure function of the scene and the logged commands, so a
// resumed run rebuilds it exactly by applying the log's records in the
// order of their steps (and in log order within a step).
#include <cstdint>
#include <optional>

#include "chute/v1/commands.pb.h"
#include "chute/v1/run.pb.h"
#include "chuted/run_command.hpp"

namespace chute::server {

class RunControl {
 public:
  // `run_time` [tau]: the run ends round(run_time / dt) steps after
  // `first_step`. `hold_at_start`: held at first_step until a Hold moves it.
  RunControl(double initial_tilt_deg, double time_step, std::optional<double> run_time,
             std::int64_t first_step = 0, bool hold_at_start = false);

  // The tilt to integrate step -> step + 1 with. Ramps: start + rate * (step + 1 - start_step) dt,
  // clamped at the target.
  double tilt_for_step(std::int64_t step) const;
  // Applies SetTilt, Pause, Resume, Stop, Hold at `step` (before step + 1);
  // other commands change nothing.
  void apply(const RunCommand& command, std::int64_t step);
  void apply(const v1::Request& request, std::int64_t step);  // apply(command_of(request), step)

  bool paused() const { return paused_; }
  bool stopped() const { return stopped_; }
  // The step count at which the run has reached its run_time (-1: none).
  std::int64_t end_step() const { return end_step_; }
  bool reached_end(std::int64_t step) const { return end_step_ >= 0 && step >= end_step_; }
  // The run integrates up to hold_step() (-1: no limit) and waits there.
  std::int64_t hold_step() const { return hold_step_; }
  bool held(std::int64_t step) const { return hold_step_ >= 0 && step >= hold_step_; }
  // A Hold waiting for this flow state (FLOW_STATE_UNSPECIFIED: none).
  v1::FlowState hold_until() const { return hold_until_; }
  // The flow state whose Hold holds the run now (FLOW_STATE_UNSPECIFIED: a plain hold).
  v1::FlowState hold_reached() const { return hold_reached_; }

 private:
  double dt_;
  double base_tilt_;  // without a ramp: the tilt; with one: where it started
  bool ramping_ = false;
  double target_ = 0.0, rate_ = 0.0;
  std::int64_t ramp_start_ = 0;
  bool paused_ = false, stopped_ = false;
  std::int64_t end_step_ = -1;
  std::int64_t hold_step_ = -1;
  v1::FlowState hold_until_ = v1::FLOW_STATE_UNSPECIFIED;
  v1::FlowState hold_reached_ = v1::FLOW_STATE_UNSPECIFIED;
};

}  // namespace chute::server
