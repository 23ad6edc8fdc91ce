#include "chuted/run_measurements.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "chute/pile_summary.hpp"
#include "chuted/stream_convert.hpp"

namespace chute::server {

namespace {

constexpr double kNone = std::numeric_limits<double>::infinity();

// One short flow window spans a profile window (at least 3 trace samples).
std::size_t flow_window_samples(const scenefile::RunConfig& config) {
  return static_cast<std::size_t>(
      std::max<std::int64_t>(3, config.profile.window / std::max<std::int64_t>(1, config.trace_interval)));
}

// The trace samples of the criteria's still window (at least 3).
std::size_t still_window_samples(const scenefile::RunConfig& config) {
  const double sample_tau =
      static_cast<double>(std::max<std::int64_t>(1, config.trace_interval)) * config.scene.engine.time_step;
  return static_cast<std::size_t>(std::max(3.0, std::round(config.flow.still_window / sample_tau)));
}

}  // namespace

RunMeasurements::RunMeasurements(const scenefile::RunConfig& config, RunEngine& engine)
    : flow_window_(flow_window_samples(config), config.flow, FlowStateWindow::kTrendWindows,
                   still_window_samples(config)),
      flow_window_tau_(static_cast<double>(flow_window_.samples()) *
                       static_cast<double>(config.trace_interval) * config.scene.engine.time_step),
      window_tilt_low_(kNone),
      window_tilt_high_(-kNone) {
  engine.start_measuring(config.profile, config.trace_interval);
}

StepMeasures RunMeasurements::after_step(RunEngine& engine) {
  StepMeasures out;
  // The tilt this step integrated with (the engine's until the next step's is set).
  const double tilt = engine.tilt_deg();
  window_tilt_low_ = std::min(window_tilt_low_, tilt);
  window_tilt_high_ = std::max(window_tilt_high_, tilt);
  EngineMeasures measured = engine.measured();
  if (measured.frame) {
    to_proto(*measured.frame, &out.profile.emplace());
    out.profile->set_min_tilt_deg(window_tilt_low_);
    out.profile->set_max_tilt_deg(window_tilt_high_);
    window_tilt_low_ = kNone;
    window_tilt_high_ = -kNone;
  }
  if (measured.summary) {
    const PileSummary& summary = *measured.summary;
    to_proto(summary, &out.trace.emplace());
    out.trace->set_tilt_deg(tilt);
    if (const std::optional<FlowState> judged =
            flow_window_.add(summary.kinetic_energy_per_particle, summary.mean_velocity_x))
      out.flow = FlowJudgement{to_proto(*judged), flow_window_tau_,
                               static_cast<double>(flow_window_.trend_span()) * flow_window_tau_};
  }
  return out;
}

}  // namespace chute::server
