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
// A pile is at rest too when it is still: the pile's mean v_x, averaged over
// a window of several of its elastic periods, below a speed (it moved less
// than still_speed x still_window in that time). An arrested pile on a long
// base rings in long-wavelength modes that damping barely touches (the long
// base's cessation at 18 deg: kinetic energy ~3e-4 per particle, mean v_x
// +-5e-3 with a period of ~8 tau, long after it stopped), so its kinetic
// energy stays above the rest level while nothing flows.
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
  double still_speed = 1e-3;           // [sqrt(g d)] |window mean of the mean v_x| below it: still
  double still_window = 20.0;          // [tau] the window it is averaged over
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

// Whether a pile whose mean v_x is sampled equally spaced in time over the
// still window is still (|mean| < still_speed). Needs at least 3 samples
// (InputError otherwise).
bool is_still(const std::vector<double>& mean_velocity_x, const FlowCriteria& criteria = {});

std::string to_string(FlowState state);

// The live flow state of a run: judged over a short window of trace samples,
// and over a long one made of the means of the last `trend_windows` short
// windows. A trend too slow to show in the short window (a pile still
// approaching its steady flow over ~100 tau, whose short windows each look
// steady) shows in the long one: a short window that would be steady is then
// accelerating or decelerating, as the long window says. The long window
// judges from 3 means on, so it is shorter than trend_windows short windows
// in a run's first ones. With `still_samples` (the trace samples of the
// criteria's still window), a window whose kinetic energy is above the rest
// level is at rest when the last still_samples samples of the mean v_x are
// still; without (0), the kinetic energy alone judges.
class FlowStateWindow {
 public:
  static constexpr std::size_t kTrendWindows = 20;

  // `samples` per short window (at least 3, InputError otherwise).
  explicit FlowStateWindow(std::size_t samples, const FlowCriteria& criteria = {},
                           std::size_t trend_windows = kTrendWindows, std::size_t still_samples = 0);

  // Adds one sample; the state once a short window is full, else nothing.
  std::optional<FlowState> add(double kinetic_energy_per_particle, double mean_velocity_x);

  std::size_t samples() const { return samples_; }
  // How many short windows the long one spans now (0 while it judges nothing).
  std::size_t trend_span() const { return means_.size() >= 3 ? means_.size() : 0; }

 private:
  std::size_t samples_, trend_windows_, still_samples_;
  FlowCriteria criteria_;
  std::deque<double> recent_;      // the last `samples_` samples
  std::deque<double> means_;       // the means of the last short windows, one per window
  std::deque<double> velocities_;  // the last `still_samples_` samples of the mean v_x
  std::size_t since_mean_ = 0;
};

}  // namespace chute
