// The long cases of the extremes suite (ctest -L extremes): runs of 1e7
// steps and the largest bases. The quick ones are in test_extremes.cpp;
// docs/physics.md records the outcome of each.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>

#include "chute/pile_summary.hpp"
#include "chute/scene.hpp"

namespace chute {
namespace {

// 1e7 steps of free flight across a periodic box: the unwrapped x must
// follow x0 + v t. Each step adds v dt to a coordinate below L, rounding by
// at most half an ulp of L; the wrapped coordinate and the image count keep
// that error from growing with the distance travelled, so after 1e7 steps
// it is at most 1e7 ulp(L) / 2 (~1e-8 d), and in practice a random walk.
TEST(ExtremesLong, TenMillionStepsOfFreeFlightKeepThePositionsPrecision) {
  EngineParameters p;
  p.gravity = 0.0;
  Particles q;
  const Vec3 r0(1.25, 2.5, 5.0), v(3.0, 0.7, 0.0);
  q.add(r0, v, Vec3::Zero(), 1.0, 1.0, false, 0);
  const PeriodicBox box{10.0, 10.0};
  Simulation sim(q, box, p, 0.0);
  const std::int64_t steps = 10'000'000;
  const auto t0 = std::chrono::steady_clock::now();
  sim.run(steps);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const Particles& r = sim.particles();
  const double t = sim.time();
  const double x = r.position[0].x() + r.image_x[0] * box.length_x;
  const double y = r.position[0].y() + r.image_y[0] * box.length_y;
  const double bound = 0.5 * static_cast<double>(steps) * std::nextafter(box.length_x, 20.0) * 0x1p-52;
  std::printf(
      "[ outcome ] 1e7 steps of free flight (%.0f s): x = %.9f, exact %.9f, error %.2e (bound %.1e); "
      "images %d\n",
      seconds, x, r0.x() + v.x() * t, x - (r0.x() + v.x() * t), bound, r.image_x[0]);
  EXPECT_EQ(sim.step_count(), steps);
  EXPECT_NEAR(x, r0.x() + v.x() * t, bound);
  EXPECT_NEAR(y, r0.y() + v.y() * t, bound);
  EXPECT_EQ(r.velocity[0], v);
  EXPECT_EQ(r.image_x[0], static_cast<int>(std::floor((r0.x() + v.x() * t) / box.length_x)));
}

// The paper's long base (200 x 10) and one ten times its area (632 x 32),
// each with a pile of a few layers: built, run, and every number finite.
TEST(ExtremesLong, TheLongBaseAndOneTenTimesItsArea) {
  for (const auto& [lx, ly] : {std::pair{200.0, 10.0}, std::pair{632.0, 32.0}}) {
    SceneSpec spec;
    spec.length_x = lx;
    spec.length_y = ly;
    spec.pile_count = std::llround(lx * ly * 3.0 * 0.6 / (3.14159265358979 / 6.0));  // h ~ 3 d at phi = 0.6
    spec.tilt_deg = 24.0;
    const auto t0 = std::chrono::steady_clock::now();
    Simulation sim = build_scene(spec);
    sim.run(2000);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const PileSummary s = summarize(sim);
    std::printf(
        "[ outcome ] base %.0f x %.0f: %zu base + %zu mobile particles, %.0f MB, built and run 2000 steps "
        "in %.0f s, KE/N %.3g\n",
        lx, ly, sim.particles().fixed_count, s.mobile_count, static_cast<double>(sim.memory_bytes()) / 1e6,
        seconds, s.kinetic_energy_per_particle);
    EXPECT_TRUE(std::isfinite(s.kinetic_energy_per_particle));
    EXPECT_TRUE(std::isfinite(s.height));
    EXPECT_LT(s.max_overlap_ratio, 0.1);
    EXPECT_EQ(s.mobile_count, static_cast<std::size_t>(spec.pile_count));
  }
}

}  // namespace
}  // namespace chute
