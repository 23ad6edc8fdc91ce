// The engine's definitions of its measures against tests/data/measures.toml,
// the test series that python/tests/test_measures_series.py also reads: the
// engine and the analysis package must give the same answers
// (docs/measures.md). The answers are closed-form results of the series'
// constructions (tests/data/make_measures.py), not outputs of either code.
#include <gtest/gtest.h>
#include <toml++/toml.h>

#include <string>
#include <vector>

#include "chute/flow_state.hpp"
#include "chute/pile_measures.hpp"

namespace chute {
namespace {

const toml::table& series_file() {
  static const toml::table file = toml::parse_file(CHUTE_SOURCE_DIR "/tests/data/measures.toml");
  return file;
}

double number(const toml::table& t, const char* key) {
  const auto value = t[key].value<double>();
  if (!value) throw std::runtime_error(std::string("measures.toml: no number '") + key + "'");
  return *value;
}

std::vector<double> numbers(const toml::table& t, const char* key) {
  const toml::array* a = t[key].as_array();
  if (a == nullptr) throw std::runtime_error(std::string("measures.toml: no array '") + key + "'");
  std::vector<double> v;
  for (const auto& x : *a) v.push_back(x.value<double>().value());
  return v;
}

const toml::array& entries(const char* key) {
  const toml::array* a = series_file()[key].as_array();
  if (a == nullptr || a->empty()) throw std::runtime_error(std::string("measures.toml: no [[") + key + "]]");
  return *a;
}

TEST(MeasureSeries, TheCriteriaDefaultsAndWindowsAreTheFilesOnes) {
  const toml::table& criteria = *series_file()["criteria"].as_table();
  const FlowCriteria defaults;
  EXPECT_EQ(defaults.rest_kinetic_energy, number(criteria, "rest_kinetic_energy"));
  EXPECT_EQ(defaults.steady_fluctuation, number(criteria, "steady_fluctuation"));
  EXPECT_EQ(defaults.trend, number(criteria, "trend"));
  EXPECT_EQ(defaults.avalanche_fluctuation, number(criteria, "avalanche_fluctuation"));
  EXPECT_EQ(defaults.still_speed, number(criteria, "still_speed"));
  EXPECT_EQ(defaults.still_window, number(criteria, "still_window"));
  const toml::table& windows = *series_file()["windows"].as_table();
  EXPECT_EQ(kBulkLow, number(windows, "bulk_low"));
  EXPECT_EQ(kBulkHigh, number(windows, "bulk_high"));
  EXPECT_EQ(kSurfaceDepth, number(windows, "surface_depth"));
}

TEST(MeasureSeries, FlowStatesAndStatistics) {
  for (const auto& node : entries("flow_state")) {
    const toml::table& s = *node.as_table();
    const std::string name = s["name"].value_or(std::string{});
    const std::vector<double> ke = numbers(s, "kinetic_energy");
    const FlowStatistics stats = flow_statistics(ke);
    EXPECT_NEAR(stats.mean, number(s, "mean"), 1e-12 * number(s, "mean")) << name;
    EXPECT_NEAR(stats.relative_trend, number(s, "relative_trend"), 1e-9) << name;
    EXPECT_NEAR(stats.relative_fluctuation, number(s, "relative_fluctuation"), 1e-9) << name;
    EXPECT_EQ(to_string(classify_flow(ke)), s["state"].value_or(std::string{})) << name;
  }
}

TEST(MeasureSeries, Stillness) {
  for (const auto& node : entries("still")) {
    const toml::table& s = *node.as_table();
    const std::string name = s["name"].value_or(std::string{});
    EXPECT_EQ(is_still(numbers(s, "mean_velocity_x")), s["still"].value<bool>().value()) << name;
  }
}

ProfileFrame frame_of(const toml::table& p) {
  ProfileFrame f;
  f.z = numbers(p, "z");
  f.volume_fraction = numbers(p, "volume_fraction");
  f.velocity_x = numbers(p, "velocity_x");
  return f;
}

TEST(MeasureSeries, ProfileMeasures) {
  for (const auto& node : entries("profile")) {
    const toml::table& p = *node.as_table();
    const std::string name = p["name"].value_or(std::string{});
    const ProfileFrame f = frame_of(p);
    const PileMeasures m = measure_pile(f, 1.0, 1.0, 1.0);
    EXPECT_NEAR(m.height, number(p, "profile_height"), 1e-12) << name;
    EXPECT_NEAR(m.bulk_volume_fraction, number(p, "bulk_volume_fraction"), 1e-12) << name;
    EXPECT_NEAR(m.depth_averaged_velocity, number(p, "depth_averaged_velocity"), 1e-12) << name;
    const std::vector<double> at = numbers(p, "surface_at"), expected = numbers(p, "surface_velocity");
    ASSERT_EQ(at.size(), expected.size()) << name;
    for (std::size_t k = 0; k < at.size(); ++k) {
      EXPECT_NEAR(surface_velocity(f, at[k]), expected[k], 1e-12) << name << " at h = " << at[k];
      EXPECT_NEAR(bulk_volume_fraction(f, at[k]), number(p, "bulk_volume_fraction"), 1e-12) << name;
    }
  }
}

}  // namespace
}  // namespace chute
