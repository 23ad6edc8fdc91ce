#include "chute/flow_state.hpp"

#include <algorithm>
#include <cmath>

#include "chute/errors.hpp"

namespace chute {

void validate(const FlowCriteria& c) {
  auto require = [](bool ok, const char* field, double value) {
    if (!ok) throw InputError(field, "must be positive and finite, got " + format_number(value));
  };
  require(c.rest_kinetic_energy > 0.0 && std::isfinite(c.rest_kinetic_energy), "rest_kinetic_energy",
          c.rest_kinetic_energy);
  require(c.steady_fluctuation > 0.0 && std::isfinite(c.steady_fluctuation), "steady_fluctuation",
          c.steady_fluctuation);
  require(c.trend > 0.0 && std::isfinite(c.trend), "trend", c.trend);
  require(c.avalanche_fluctuation > c.steady_fluctuation && std::isfinite(c.avalanche_fluctuation),
          "avalanche_fluctuation", c.avalanche_fluctuation);
  require(c.still_speed > 0.0 && std::isfinite(c.still_speed), "still_speed", c.still_speed);
  require(c.still_window > 0.0 && std::isfinite(c.still_window), "still_window", c.still_window);
}

FlowStatistics flow_statistics(const std::vector<double>& ke) {
  if (ke.size() < 3)
    throw InputError("samples", "a flow state needs at least 3 samples, got " + std::to_string(ke.size()));
  const auto n = static_cast<double>(ke.size());
  double mean = 0.0, t_mean = 0.5 * (n - 1.0);
  for (double e : ke) mean += e / n;
  // Least-squares slope against the sample index; the trend is the fitted
  // change over the whole window. The fluctuation is measured about the fit,
  // so that a steady ramp counts as a trend, not as noise.
  double s_te = 0.0, s_tt = 0.0;
  for (std::size_t k = 0; k < ke.size(); ++k) {
    const double t = static_cast<double>(k) - t_mean;
    s_te += t * (ke[k] - mean);
    s_tt += t * t;
  }
  const double slope = s_te / s_tt;
  double residual = 0.0;
  for (std::size_t k = 0; k < ke.size(); ++k) {
    const double fit = mean + slope * (static_cast<double>(k) - t_mean);
    residual += (ke[k] - fit) * (ke[k] - fit) / n;
  }
  FlowStatistics s;
  s.mean = mean;
  if (mean > 0.0) {
    s.relative_fluctuation = std::sqrt(residual) / mean;
    s.relative_trend = slope * (n - 1.0) / mean;
  }
  return s;
}

FlowState classify_flow(const std::vector<double>& ke, const FlowCriteria& c) {
  const FlowStatistics s = flow_statistics(ke);
  if (s.mean < c.rest_kinetic_energy) return FlowState::at_rest;
  // A trend counts when it is both large and larger than the scatter about
  // it: the bursts of an avalanching pile make spurious trends in a window.
  const bool trending = std::abs(s.relative_trend) > std::max(c.trend, s.relative_fluctuation);
  if (trending && s.relative_trend > 0.0) return FlowState::accelerating;
  if (trending) return FlowState::decelerating;
  if (s.relative_fluctuation < c.steady_fluctuation) return FlowState::steady;
  if (s.relative_fluctuation >= c.avalanche_fluctuation) return FlowState::avalanching;
  return FlowState::irregular;
}

bool is_still(const std::vector<double>& v, const FlowCriteria& c) {
  if (v.size() < 3)
    throw InputError("samples", "stillness needs at least 3 samples, got " + std::to_string(v.size()));
  double mean = 0.0;
  for (double x : v) mean += x / static_cast<double>(v.size());
  return std::abs(mean) < c.still_speed;
}

FlowStateWindow::FlowStateWindow(std::size_t samples, const FlowCriteria& criteria, std::size_t trend_windows,
                                 std::size_t still_samples)
    : samples_(samples), trend_windows_(trend_windows), still_samples_(still_samples), criteria_(criteria) {
  if (samples < 3)
    throw InputError("samples",
                     "a flow-state window needs at least 3 samples, got " + std::to_string(samples));
  if (still_samples != 0 && still_samples < 3)
    throw InputError("still_samples",
                     "a still window needs at least 3 samples, got " + std::to_string(still_samples));
  validate(criteria);
}

std::optional<FlowState> FlowStateWindow::add(double ke, double mean_velocity_x) {
  recent_.push_back(ke);
  if (recent_.size() > samples_) recent_.pop_front();
  if (still_samples_ != 0) {
    velocities_.push_back(mean_velocity_x);
    if (velocities_.size() > still_samples_) velocities_.pop_front();
  }
  // One mean per short window, of consecutive windows that do not overlap.
  if (++since_mean_ == samples_) {
    since_mean_ = 0;
    double sum = 0.0;
    for (double e : recent_) sum += e;
    means_.push_back(sum / static_cast<double>(recent_.size()));
    if (means_.size() > trend_windows_) means_.pop_front();
  }
  if (recent_.size() < samples_) return std::nullopt;
  const FlowState now = classify_flow(std::vector<double>(recent_.begin(), recent_.end()), criteria_);
  if (now != FlowState::at_rest && still_samples_ != 0 && velocities_.size() == still_samples_ &&
      is_still(std::vector<double>(velocities_.begin(), velocities_.end()), criteria_))
    return FlowState::at_rest;
  if (now != FlowState::steady || trend_span() == 0) return now;
  const FlowState slow = classify_flow(std::vector<double>(means_.begin(), means_.end()), criteria_);
  return slow == FlowState::accelerating || slow == FlowState::decelerating ? slow : now;
}

std::string to_string(FlowState state) {
  switch (state) {
    case FlowState::at_rest:
      return "at_rest";
    case FlowState::steady:
      return "steady";
    case FlowState::accelerating:
      return "accelerating";
    case FlowState::decelerating:
      return "decelerating";
    case FlowState::avalanching:
      return "avalanching";
    case FlowState::irregular:
      return "irregular";
  }
  return "unknown";
}

}  // namespace chute
