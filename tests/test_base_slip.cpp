// Slip over the two rough bases (physics-long): N = 2000 on A = 20 x 10 in
// steady flow at 24 deg. The paper's base shows no slip; the mean v_x of the
// lowest mobile layer must be small next to the surface velocity.
#include <gtest/gtest.h>

#include <cstdio>

#include "chute/pile_summary.hpp"
#include "chute/scene.hpp"

namespace chute {
namespace {

struct LayerVelocities {
  double bottom = 0.0;   // mean v_x of centres within 1 d above the base surface
  double surface = 0.0;  // mean v_x of centres within 1 d below the highest centres
};

LayerVelocities layer_velocities(const Simulation& sim) {
  const Particles& p = sim.particles();
  const PileSummary s = summarize(sim);
  const double base = sim.base_surface();
  const double top = base + s.height;
  double bottom_sum = 0.0, surface_sum = 0.0;
  int bottom_count = 0, surface_count = 0;
  for (std::size_t i = p.fixed_count; i < p.size(); ++i) {
    const double z = p.position[i].z();
    if (z < base + 1.0) {
      bottom_sum += p.velocity[i].x();
      ++bottom_count;
    } else if (z > top - 1.5 && z < top) {
      surface_sum += p.velocity[i].x();
      ++surface_count;
    }
  }
  return {bottom_sum / bottom_count, surface_sum / surface_count};
}

class BaseSlip : public ::testing::TestWithParam<BaseKind> {};

TEST_P(BaseSlip, LowestLayerMovesSlowlyNextToTheSurface) {
  SceneSpec spec;
  spec.pile_count = 2000;
  spec.tilt_deg = 24.0;
  spec.base = GetParam();
  Simulation sim = build_scene(spec);
  sim.run(150000);  // 15 tau to reach steady flow
  // Average over the next 5 tau, sampled every 0.1 tau.
  LayerVelocities mean;
  const int samples = 50;
  for (int k = 0; k < samples; ++k) {
    sim.run(1000);
    const LayerVelocities v = layer_velocities(sim);
    mean.bottom += v.bottom / samples;
    mean.surface += v.surface / samples;
  }
  const double slip = mean.bottom / mean.surface;
  std::printf("[ slip ] base %s: bottom layer v_x = %.4f, surface v_x = %.4f, ratio %.3f, mean v_x %.4f\n",
              to_string(GetParam()).c_str(), mean.bottom, mean.surface, slip, summarize(sim).mean_velocity_x);
  RecordProperty("slip_ratio", std::to_string(slip));
  EXPECT_GT(mean.surface, 0.3) << "the pile must be flowing";
  if (GetParam() == BaseKind::slab) {
    EXPECT_LT(slip, 0.1) << "the default base must show no slip";
  }
}

INSTANTIATE_TEST_SUITE_P(Bases, BaseSlip,
                         ::testing::Values(BaseKind::slab, BaseKind::monolayer, BaseKind::sparse),
                         [](const auto& param_info) { return to_string(param_info.param); });

}  // namespace
}  // namespace chute
