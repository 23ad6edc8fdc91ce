#pragma once
// A run's control state: tilt (step change or ramp), paused, stopped, end
// step. A pure function of the scene and the logged commands, so a resumed
// run rebuilds it exactly by applying the log's records in order.
#include <cstdint>
#include <optional>

#include "chute/v1/commands.pb.h"

namespace chute::server {

class RunControl {
 public:
  // `run_time` [tau]: the run ends after round(run_time / dt) steps.
  RunControl(double initial_tilt_deg, double time_step, std::optional<double> run_time);

  // The tilt to integrate step -> step + 1 with. Ramps: start + rate * (step + 1 - start_step) dt,
  // clamped at the target.
  double tilt_for_step(std::int64_t step) const;
  // Applies SetTilt, Pause, Resume, Stop accepted at `step` (applied before step + 1);
  // other commands change nothing.
  void apply(const v1::Request& request, std::int64_t step);

  bool paused() const { return paused_; }
  bool stopped() const { return stopped_; }
  // The step count at which the run has reached its run_time (-1: none).
  std::int64_t end_step() const { return end_step_; }
  bool reached_end(std::int64_t step) const { return end_step_ >= 0 && step >= end_step_; }

 private:
  double dt_;
  double base_tilt_;  // without a ramp: the tilt; with one: where it started
  bool ramping_ = false;
  double target_ = 0.0, rate_ = 0.0;
  std::int64_t ramp_start_ = 0;
  bool paused_ = false, stopped_ = false;
  std::int64_t end_step_ = -1;
};

}  // namespace chute::server
