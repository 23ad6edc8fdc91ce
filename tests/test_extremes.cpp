// The engine at the edges of its inputs. Each case either runs correctly
// (checked against something independent), is refused with an error naming
// the field, or stops with an IntegrationError naming the step and the
// particle: never a NaN, never a hang. docs/physics.md records the outcome
// of each ("Stability at the extremes"); the [ outcome ] lines printed here
// are what it quotes. The long cases are in test_extremes_long.cpp.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "chute/depth_profile.hpp"
#include "chute/errors.hpp"
#include "chute/pile_measures.hpp"
#include "chute/pile_summary.hpp"
#include "chute/scene.hpp"
#include "head_on.hpp"

namespace chute {
namespace {

bool finite(const Vec3& v) { return std::isfinite(v.x()) && std::isfinite(v.y()) && std::isfinite(v.z()); }

void expect_finite_state(const Simulation& sim) {
  const Particles& p = sim.particles();
  for (std::size_t i = 0; i < p.size(); ++i) {
    ASSERT_TRUE(finite(p.position[i]) && finite(p.velocity[i]) && finite(p.angular_velocity[i]) &&
                finite(p.force[i]) && finite(p.torque[i]))
        << "particle " << p.id[i];
  }
}

// Every number a driver prints or streams for this state: the summary and a
// profile frame's bulk measures (a frame of a few samples).
void expect_finite_outputs(Simulation& sim) {
  const PileSummary s = summarize(sim);
  for (const double x : {s.kinetic_energy_per_particle, s.potential_energy_per_particle,
                         s.elastic_energy_per_particle, s.mean_velocity_x, s.height, s.max_overlap_ratio})
    EXPECT_TRUE(std::isfinite(x));
  DepthProfiler profiler(ProfileSpec{0.5, 0.0, 300, 100}, sim);
  while (!profiler.frame_ready()) {
    sim.step();
    if (profiler.due(sim.step_count())) profiler.sample(sim);
  }
  const ProfileFrame f = profiler.take_frame();
  const PileMeasures m = measure_pile(
      f, static_cast<double>(sim.particles().mobile_count()) * std::numbers::pi / 6.0, sim.box().area(), 1.0);
  for (const double x :
       {m.bulk_volume_fraction, m.height, m.surface_velocity, m.depth_averaged_velocity, m.froude_number})
    EXPECT_TRUE(std::isfinite(x));
  for (std::size_t b = 0; b < f.bins(); ++b) {
    EXPECT_TRUE(std::isfinite(f.volume_fraction[b]) && std::isfinite(f.velocity_x[b]) &&
                std::isfinite(f.temperature[b]) && std::isfinite(f.stress(kXZ, b)))
        << "bin " << b;
  }
}

SceneSpec small_scene(std::int64_t n, double tilt) {
  SceneSpec s;
  s.length_x = 8.0;
  s.length_y = 6.0;
  s.pile_count = n;
  s.tilt_deg = tilt;
  s.base = BaseKind::monolayer;
  return s;
}

// Two unit spheres meeting head-on at `v`, without gravity: the rebound
// speed over the impact speed, or the IntegrationError's text.
struct Outcome {
  bool ok;
  double restitution;
  std::string error;
};
Outcome head_on(const EngineParameters& p, double v) {
  try {
    return {true, testing::head_on_collision(p, v).restitution, ""};
  } catch (const IntegrationError& e) {
    return {false, 0.0, e.what()};
  }
}

// dt below, at and above the largest step validate() accepts (half the
// Verlet limit), for stiffnesses over five decades, at the impact speed the
// limit assumes. At the Verlet limit itself (twice the accepted step) a
// collision is far from resolved and may gain energy: that is why the
// accepted step is half of it.
TEST(Extremes, TimeStepAroundTheStabilityLimitForStiffnessesFrom5e4To2e8) {
  for (const double k_n : {5.0e4, 2.0e5, 2.0e8}) {
    EngineParameters p;
    p.contact.k_n = k_n;
    p.contact.k_t = 2.0 / 7.0 * k_n;
    const double limit = largest_time_step(p.contact, 1.0, p.max_impact_speed);
    EXPECT_DOUBLE_EQ(limit, 0.5 * stable_time_step(p.contact, 1.0, p.max_impact_speed));
    p.time_step = 1.01 * limit;
    try {
      validate(p, 1.0);
      ADD_FAILURE() << "dt above the limit accepted at k_n = " << k_n;
    } catch (const InputError& e) {
      EXPECT_EQ(e.field(), "time_step");
    }
    // A fine step is the reference for the restitution.
    p.time_step = limit / 100.0;
    const Outcome fine = head_on(p, p.max_impact_speed);
    ASSERT_TRUE(fine.ok) << fine.error;
    for (const double fraction : {0.5, 0.99, 1.0}) {
      p.time_step = fraction * limit;
      EXPECT_NO_THROW(validate(p, 1.0));
      const Outcome o = head_on(p, p.max_impact_speed);
      std::printf(
          "[ outcome ] k_n = %.0e, dt = %.2f x the accepted limit (%.3g tau): %s e = %.4f (fine step %.4f)\n",
          k_n, fraction, p.time_step, o.ok ? "collides," : o.error.c_str(), o.restitution, fine.restitution);
      ASSERT_TRUE(o.ok) << o.error;
      ASSERT_TRUE(std::isfinite(o.restitution));
      // Bounded, and within 3 % of the resolved collision. A nearly elastic
      // contact (k_n = 2e8 with the paper's gamma_n: e = 0.9994) may come
      // out slightly above 1 (+1.7 % at the limit): an error of the coarse
      // step, not a runaway (which gives e ~ 2 at the Verlet limit).
      EXPECT_LT(o.restitution, 1.02);
      EXPECT_NEAR(o.restitution, fine.restitution, 0.03);
    }
    // At the Verlet limit itself (twice the accepted step) the same collision
    // is far from resolved, and for the paper's law and stiffer ones makes
    // energy: the reason for the margin. validate() refuses that step
    // at max_impact_speed 10, so it is admitted here by declaring slower
    // impacts (the accepted step grows as the impact speed falls) and a
    // looser overlap check, and the collision is still run at 10.
    p.time_step = stable_time_step(p.contact, 1.0, p.max_impact_speed);
    const double v = p.max_impact_speed;
    p.max_impact_speed = 0.01 * v;
    p.max_overlap_fraction = 0.5;
    ASSERT_NO_THROW(validate(p, 1.0));
    const Outcome verlet = head_on(p, v);
    std::printf("[ outcome ] k_n = %.0e, dt = the Verlet limit (%.3g tau): %s e = %.4f\n", k_n, p.time_step,
                verlet.ok ? "collides," : verlet.error.c_str(), verlet.restitution);
    ASSERT_TRUE(verlet.ok) << verlet.error;
    EXPECT_GT(std::abs(verlet.restitution - fine.restitution), 0.1);
    if (k_n >= 2.0e5) {
      EXPECT_GT(verlet.restitution, 1.0);
    }
  }
  // Softer still, an impact at max_impact_speed overlaps beyond the limit:
  // refused before the run, naming k_n.
  EngineParameters soft;
  soft.contact.k_n = 2.0e3;
  soft.contact.k_t = 2.0 / 7.0 * 2.0e3;
  soft.time_step = 1e-4;
  try {
    validate(soft, 1.0);
    ADD_FAILURE() << "k_n = 2e3 accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "k_n");
    EXPECT_NE(std::string(e.what()).find("max_overlap_fraction"), std::string::npos) << e.what();
    std::printf("[ outcome ] k_n = 2e3: %s\n", e.what());
  }
  soft.max_impact_speed = 2.0;  // a slow flow is fine with it
  EXPECT_NO_THROW(validate(soft, 1.0));
}

// 89.9 deg is allowed (90 is not): gravity along the base, almost no weight
// on it, so the pile falls freely along x: its mean v_x grows at g sin(theta).
TEST(Extremes, TiltFromZeroTo89Point9DegreesMidRun) {
  Simulation sim = build_scene(small_scene(200, 0.0));
  sim.run(2000);
  EXPECT_LT(summarize(sim).kinetic_energy_per_particle, 1e-3);
  sim.set_tilt_deg(89.9);
  const double v0 = summarize(sim).mean_velocity_x;
  sim.run(10000);  // 1 tau
  const double gained = summarize(sim).mean_velocity_x - v0;
  const double free_fall = std::sin(89.9 * std::numbers::pi / 180.0) * 1.0;
  std::printf("[ outcome ] tilt 0 -> 89.9 deg: mean v_x gained %.4f in 1 tau (free fall %.4f)\n", gained,
              free_fall);
  // The top of the pile falls freely; the bottom layer, caught in the base's
  // hollows, is held back by the bumps it must climb over.
  EXPECT_LE(gained, free_fall * 1.001);
  EXPECT_GT(gained, 0.5 * free_fall);
  expect_finite_state(sim);
  sim.set_tilt_deg(0.0);  // and back: the flow is then stopped by the base
  sim.run(5000);
  expect_finite_outputs(sim);
  try {
    sim.set_tilt_deg(90.0);
    FAIL() << "90 deg accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "tilt_deg");
  }
}

// From 100 d the sphere meets the base at sqrt(2 g 100) = 14.1 sqrt(g d),
// above max_impact_speed (10): the overlap stays under its limit, and the
// bounce loses energy.
TEST(Extremes, ASphereDroppedFrom100dBouncesOffTheBase) {
  Simulation settled = build_scene(small_scene(1, 0.0));
  Particles p = settled.particles();
  const std::size_t i = p.fixed_count;
  const double surface = settled.base_surface();
  p.position[i].z() = surface + 0.5 + 100.0;
  p.velocity[i] = Vec3::Zero();
  p.angular_velocity[i] = Vec3::Zero();
  Simulation sim(p, settled.box(), settled.parameters(), 0.0);
  const double impact = std::sqrt(2.0 * 100.0);
  double fastest_down = 0.0, highest_after = 0.0, worst_overlap = 0.0;
  bool bounced = false;
  for (int s = 0; s < 200000; ++s) {  // 20 tau: the fall is 14.1 tau
    sim.step();
    const double vz = sim.particles().velocity[i].z();
    worst_overlap = std::max(worst_overlap, sim.last_contacts().max_overlap_ratio);
    if (!bounced) {
      fastest_down = std::max(fastest_down, -vz);
      bounced = vz > 0.0 && sim.last_contacts().contact_count == 0 && fastest_down > 10.0;
    } else {
      highest_after = std::max(highest_after, sim.particles().position[i].z() - surface - 0.5);
    }
  }
  std::printf(
      "[ outcome ] drop from 100 d: impact %.2f (free fall %.2f), deepest overlap %.4f d, rebound to %.1f "
      "d\n",
      fastest_down, impact, worst_overlap, highest_after);
  EXPECT_NEAR(fastest_down, impact, 0.01 * impact);
  EXPECT_TRUE(bounced);
  EXPECT_LT(worst_overlap, settled.parameters().max_overlap_fraction);
  EXPECT_LT(highest_after, 100.0);  // energy lost, none made
  expect_finite_state(sim);
}

// Without friction no contact exerts a torque, so a pile that starts without
// spin keeps none; with mu = 1e6 the tangential springs never slide, and the
// run stays finite.
TEST(Extremes, FrictionlessAndVeryRoughPiles) {
  for (const double mu : {0.0, 1.0e6}) {
    SceneSpec spec = small_scene(200, 24.0);
    spec.engine.contact.mu = mu;
    spec.settle_friction = std::min(mu, 0.25);
    Simulation sim = build_scene(spec);
    sim.run(5000);
    expect_finite_state(sim);
    double spin = 0.0;
    const Particles& p = sim.particles();
    for (std::size_t k = p.fixed_count; k < p.size(); ++k)
      spin = std::max(spin, p.angular_velocity[k].norm());
    std::printf("[ outcome ] mu = %g: largest spin %.3g after 0.5 tau at 24 deg, KE/N %.3g\n", mu, spin,
                summarize(sim).kinetic_energy_per_particle);
    if (mu == 0.0) {
      EXPECT_EQ(spin, 0.0);
    }
    expect_finite_outputs(sim);
  }
}

// The smallest piles: one sphere, and fewer than a layer. Every output stays
// finite (a profile of a pile one sphere high has no bulk).
TEST(Extremes, OneSphereAndAPileThinnerThanOneLayer) {
  for (const std::int64_t n : {1, 10}) {
    Simulation sim = build_scene(small_scene(n, 24.0));
    sim.run(5000);
    expect_finite_state(sim);
    expect_finite_outputs(sim);
    std::printf("[ outcome ] N = %lld at 24 deg: KE/N %.3g, mean v_x %.3g after 0.5 tau\n",
                static_cast<long long>(n), summarize(sim).kinetic_energy_per_particle,
                summarize(sim).mean_velocity_x);
  }
}

// Polydispersity just inside its limit (0.5 is refused: the smallest sphere
// would vanish); the time-step limit follows the smallest diameter.
TEST(Extremes, PolydispersityAtItsLimit) {
  SceneSpec spec = small_scene(200, 24.0);
  spec.polydispersity = 0.3;
  Simulation sim = build_scene(spec);
  sim.run(5000);
  expect_finite_state(sim);
  expect_finite_outputs(sim);
  spec.polydispersity = 0.31;
  EXPECT_THROW(validate(spec), InputError);
}

}  // namespace
}  // namespace chute
