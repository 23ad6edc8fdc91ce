// The estimate a server admits runs by (memory_estimate.hpp), against the
// scenes themselves once built and sheared: it must never fall short of
// what they hold, nor exceed it by more than 2.5 times.
#include <gtest/gtest.h>

#include <filesystem>

#include "chute/depth_profile.hpp"
#include "chute/memory_estimate.hpp"
#include "chute/scene.hpp"
#include "chute_io/checkpoint.hpp"
#include "test_util.hpp"

namespace {

using chute::BaseKind;

chute::SceneSpec small(BaseKind base, std::int64_t n, double lx, double ly) {
  chute::SceneSpec s;
  s.base = base;
  s.pile_count = n;
  s.length_x = lx;
  s.length_y = ly;
  s.settle_time = 1.0;
  s.relax_time = 0.1;
  return s;
}

struct Case {
  const char* name;
  chute::SceneSpec spec;
};

class MemoryEstimate : public chute::testing::TempDirTest, public ::testing::WithParamInterface<Case> {};

TEST_P(MemoryEstimate, NeverFallsShortOfABuiltAndShearedSceneNorExceedsItTwoAndAHalfTimes) {
  const chute::SceneSpec& spec = GetParam().spec;
  const chute::MemoryEstimate e = chute::estimate_memory(spec);
  chute::Simulation sim = chute::build_scene(spec);
  sim.run(2000);  // flowing at 24 deg: the pile shears and the list is rebuilt
  const auto actual = static_cast<double>(sim.memory_bytes());
  const double ratio = static_cast<double>(e.simulation_bytes) / actual;
  RecordProperty("estimate_over_actual", std::to_string(ratio));
  std::printf("%s: base %zu (estimate %lld), pairs %zu (estimate %lld), %.0f bytes (estimate %lld, x %.2f)\n",
              GetParam().name, sim.particles().fixed_count, static_cast<long long>(e.base_particles),
              sim.neighbour_list().pair_count(), static_cast<long long>(e.pairs), actual,
              static_cast<long long>(e.simulation_bytes), ratio);
  EXPECT_GE(e.base_particles, static_cast<std::int64_t>(sim.particles().fixed_count));
  EXPECT_GE(e.pairs, static_cast<std::int64_t>(sim.neighbour_list().pair_count()));
  EXPECT_GE(ratio, 1.0);
  EXPECT_LE(ratio, 2.5);

  const std::string file = this->file("state.h5");
  chute_io::write_checkpoint(file, sim.state(), {});
  const auto checkpoint = static_cast<double>(std::filesystem::file_size(file));
  std::printf("%s: checkpoint %.0f bytes (estimate %lld)\n", GetParam().name, checkpoint,
              static_cast<long long>(e.checkpoint_bytes));
  EXPECT_GE(static_cast<double>(e.checkpoint_bytes), checkpoint);
  EXPECT_LE(static_cast<double>(e.checkpoint_bytes), 3.0 * checkpoint);

  chute::ProfileSpec profile;
  profile.bin_width = 0.25;
  const chute::ProfileEstimate p = chute::estimate_profile(profile, spec);
  const chute::DepthProfiler profiler(profile, sim);
  EXPECT_GE(p.bins, static_cast<std::int64_t>(profiler.bins()));
  EXPECT_LE(p.bins, 2 * static_cast<std::int64_t>(profiler.bins()));
  profile.height = 40.0;
  EXPECT_EQ(chute::estimate_profile(profile, spec).bins,
            static_cast<std::int64_t>(chute::DepthProfiler(profile, sim).bins()));
}

chute::SceneSpec polydisperse() {
  chute::SceneSpec s = small(BaseKind::monolayer, 800, 10.0, 8.0);
  s.polydispersity = 0.2;
  return s;
}

chute::SceneSpec sparse() {
  chute::SceneSpec s = small(BaseKind::sparse, 800, 10.0, 8.0);
  s.base_diameter = 1.5;
  return s;
}

chute::SceneSpec frictionless() {
  chute::SceneSpec s = small(BaseKind::monolayer, 800, 10.0, 8.0);
  s.engine.contact.mu = 0.0;
  return s;
}

INSTANTIATE_TEST_SUITE_P(Scenes, MemoryEstimate,
                         ::testing::Values(Case{"monolayer", small(BaseKind::monolayer, 1500, 10.0, 8.0)},
                                           Case{"slab", small(BaseKind::slab, 800, 10.0, 8.0)},
                                           Case{"sparse", sparse()}, Case{"polydisperse", polydisperse()},
                                           Case{"frictionless", frictionless()}),
                         [](const auto& test) { return std::string(test.param.name); });

}  // namespace
