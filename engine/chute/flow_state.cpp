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

FlowStateWindow::FlowStateWindow(std::size_t samples, const FlowCriteria& criteria, std::size_t trend_windows)
    : samples_(samples), trend_windows_(trend_windows), criteria_(criteria) {
  if (samples < 3)
    throw InputError("samples",
                     "a flow-state window needs at least 3 samples, got " + std::to_string(samples));
  validate(criteria);
}

std::optional<FlowState> FlowStateWindow::add(double ke) {
  recent_.push_back(ke);
  if (recent_.size() > samples_) recent_.pop_front();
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
