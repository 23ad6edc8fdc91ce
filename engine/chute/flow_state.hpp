#pragma once
// The paper's criteria for the state of a flow, written as code. They read
// a trace of the kinetic energy per particle over a window:
//   at rest       the mean is below a threshold;
//   steady        fluctuations (standard deviation) under 10 % of the mean and no trend;
//   accelerating  a sustained growth: the least-squares trend over the window
//                 exceeds 25 % of the mean and the scatter about the trend
//                 (unstable flow above theta_max). A steady flow may wander
//                 within +-10 % of its mean (the paper's bound) over times
//                 longer than a window: that alone makes an apparent trend of
//                 up to 20 %, so a trend must be larger than that;
//   decelerating  the same, downwards (a flow coming to rest);
//   avalanching   no trend but fluctuations of order one (std >= 50 % of the mean)
//                 around a small mean;
//   irregular     none of these (between steady and avalanching).
#include <cstddef>
#include <deque>
#include <optional>
#include <string>
#include <vector>

namespace chute {

enum class FlowState { at_rest, steady, accelerating, decelerating, avalanching, irregular };

struct FlowCriteria {
  double rest_kinetic_energy = 1e-4;   // per particle [m g d]
  double steady_fluctuation = 0.10;    // std / mean
  double trend = 0.25;                 // |change over the window| / mean, from the linear fit
  double avalanche_fluctuation = 0.5;  // std / mean
};

struct FlowStatistics {
  double mean = 0.0;
  double relative_fluctuation = 0.0;  // std / mean
  double relative_trend = 0.0;        // fitted change over the window / mean
};

// Refuses criteria that cannot classify (InputError naming the field).
void validate(const FlowCriteria& criteria);

// Samples equally spaced in time. Needs at least 3 samples (InputError otherwise).
FlowStatistics flow_statistics(const std::vector<double>& kinetic_energy_per_particle);
FlowState classify_flow(const std::vector<double>& kinetic_energy_per_particle,
                        const FlowCriteria& criteria = {});

std::string to_string(FlowState state);

// The live flow state of a run: judged over a short window of trace samples,
// and over a long one made of the means of the last `trend_windows` short
// windows. A trend too slow to show in the short window (a pile still
// approaching its steady flow over ~100 tau, whose short windows each look
// steady) shows in the long one: a short window that would be steady is then
// accelerating or decelerating, as the long window says. The long window
// judges from 3 means on, so it is shorter than trend_windows short windows
// in a run's first ones.
class FlowStateWindow {
 public:
  static constexpr std::size_t kTrendWindows = 20;

  // `samples` per short window (at least 3, InputError otherwise).
  explicit FlowStateWindow(std::size_t samples, const FlowCriteria& criteria = {},
                           std::size_t trend_windows = kTrendWindows);

  // Adds one sample; the state once a short window is full, else nothing.
  std::optional<FlowState> add(double kinetic_energy_per_particle);

  std::size_t samples() const { return samples_; }
  // How many short windows the long one spans now (0 while it judges nothing).
  std::size_t trend_span() const { return means_.size() >= 3 ? means_.size() : 0; }

 private:
  std::size_t samples_, trend_windows_;
  FlowCriteria criteria_;
  std::deque<double> recent_;  // the last `samples_` samples
  std::deque<double> means_;   // the means of the last short windows, one per window
  std::size_t since_mean_ = 0;
};

}  // namespace chute
