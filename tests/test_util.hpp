#pragma once
// Helpers shared by the suites: bit-for-bit comparisons of states, and a
// temporary folder per test.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "chute/neighbour_list.hpp"
#include "chute/particles.hpp"

namespace chute::testing {

// Bit-for-bit equality: tells -0.0 from 0.0, where == does not.
template <class T>
bool same_bits(const T& a, const T& b) {
  return std::memcmp(static_cast<const void*>(&a), static_cast<const void*>(&b), sizeof(T)) == 0;
}
template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(static_cast<const void*>(a.data()), static_cast<const void*>(b.data()),
                                   a.size() * sizeof(T)) == 0);
}

// Particles compared by id, bit for bit: a restored run may store them in
// another order. "" when they are the same, else what differs first.
inline std::string difference_by_id(const chute::Particles& a, const chute::Particles& b) {
  if (a.size() != b.size())
    return "particle counts differ: " + std::to_string(a.size()) + " and " + std::to_string(b.size());
  if (a.fixed_count != b.fixed_count) return "fixed counts differ";
  std::vector<std::size_t> index_b(b.size());
  for (std::size_t i = 0; i < b.size(); ++i) index_b[static_cast<std::size_t>(b.id[i])] = i;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const std::size_t j = index_b[static_cast<std::size_t>(a.id[i])];
    const bool same = same_bits(a.position[i], b.position[j]) && same_bits(a.velocity[i], b.velocity[j]) &&
                      same_bits(a.angular_velocity[i], b.angular_velocity[j]) &&
                      same_bits(a.force[i], b.force[j]) && same_bits(a.torque[i], b.torque[j]) &&
                      same_bits(a.diameter[i], b.diameter[j]) && same_bits(a.mass[i], b.mass[j]) &&
                      a.image_x[i] == b.image_x[j] && a.image_y[i] == b.image_y[j] &&
                      a.is_fixed(i) == b.is_fixed(j);
    if (!same) return "particle " + std::to_string(a.id[i]) + " differs";
  }
  return "";
}

inline void expect_same_by_id(const chute::Particles& a, const chute::Particles& b) {
  const std::string difference = difference_by_id(a, b);
  ASSERT_TRUE(difference.empty()) << difference;
}

inline void expect_same_contacts(const std::vector<chute::ContactHistory>& a,
                                 const std::vector<chute::ContactHistory>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    ASSERT_EQ(a[k].id_first, b[k].id_first) << "contact " << k;
    ASSERT_EQ(a[k].id_second, b[k].id_second) << "contact " << k;
    ASSERT_TRUE(same_bits(a[k].tangential_displacement, b[k].tangential_displacement)) << "contact " << k;
  }
}

// A fresh folder per test, removed afterwards. Named by test and process, as
// ctest runs the tests of one suite in parallel processes.
class TempDirTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* test = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = std::filesystem::temp_directory_path() /
           ("chute_io_" + std::string(test->name()) + "_" + std::to_string(::getpid()));
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string file(const std::string& name) const { return (dir_ / name).string(); }

  std::filesystem::path dir_;
};

}  // namespace chute::testing
