// Scene building: determinism from the seed, the settled pile, the bases'
// impenetrability, and the refusal of bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>

#include "chute/depth_profile.hpp"  // sphere_volume_between, tested in test_depth_profile
#include "chute/errors.hpp"
#include "chute/pile_summary.hpp"
#include "chute/scene.hpp"

namespace chute {
namespace {

SceneSpec small_scene(BaseKind base) {
  SceneSpec s;
  s.length_x = 8.0;
  s.length_y = 6.0;
  s.pile_count = 400;
  s.tilt_deg = 0.0;
  s.base = base;
  return s;
}

void expect_identical(const Particles& a, const Particles& b) {
  ASSERT_EQ(a.size(), b.size());
  ASSERT_EQ(a.fixed_count, b.fixed_count);
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a.id[i], b.id[i]);
    ASSERT_EQ(a.position[i], b.position[i]) << "particle " << a.id[i];
    ASSERT_EQ(a.velocity[i], b.velocity[i]) << "particle " << a.id[i];
    ASSERT_EQ(a.angular_velocity[i], b.angular_velocity[i]) << "particle " << a.id[i];
    ASSERT_EQ(a.force[i], b.force[i]) << "particle " << a.id[i];
    ASSERT_EQ(a.diameter[i], b.diameter[i]);
  }
}

TEST(Scene, SameSeedGivesBitIdenticalBasePileAndTrajectory) {
  SceneSpec spec = small_scene(BaseKind::slab);
  spec.tilt_deg = 32.0;
  spec.polydispersity = 0.05;
  Simulation a = build_scene(spec);
  Simulation b = build_scene(spec);
  expect_identical(a.particles(), b.particles());
  a.run(8000);
  b.run(8000);
  expect_identical(a.particles(), b.particles());
  EXPECT_GT(a.neighbour_list().build_count(), 2u) << "the run should cross neighbour-list rebuilds";

  spec.seed = 2;
  Simulation c = build_scene(spec);
  EXPECT_NE(c.particles().position[0], a.particles().position[0]) << "another seed, another base";
}

// FNV-1a over the bytes of every particle's position and velocity.
std::uint64_t state_hash(const Particles& p) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  const auto mix = [&h](const Vec3& v) {
    for (int k = 0; k < 3; ++k) {
      unsigned char bytes[sizeof(double)];
      std::memcpy(bytes, &v[k], sizeof(double));
      for (unsigned char b : bytes) h = (h ^ b) * 0x100000001b3ULL;
    }
  };
  for (std::size_t i = 0; i < p.size(); ++i) {
    mix(p.position[i]);
    mix(p.velocity[i]);
  }
  return h;
}

// A seed builds the same scene with any compiler: the random draws of one
// position or velocity are sequenced one by one (C++ leaves the order of a
// call's arguments unspecified; GCC took the last first and clang the first,
// which gave the same seed two bases). The value is the one the committed
// campaigns' builds (GCC) give; a build by another compiler must give it too
// (tests/sanitize.sh runs this suite with clang).
TEST(Scene, ASeedBuildsTheSameSceneWithAnyCompiler) {
  SceneSpec spec = small_scene(BaseKind::monolayer);
  spec.pile_count = 200;
  spec.settle_time = 0.2;
  spec.relax_time = 0.05;
  const Simulation sim = build_scene(spec);
  EXPECT_EQ(sim.particles().fixed_count, 37u);
  EXPECT_EQ(state_hash(sim.particles()), 18423635721464306014ULL);
}

TEST(Scene, SettledPileIsAtRestWithRandomCloseVolumeFraction) {
  SceneSpec spec = small_scene(BaseKind::slab);
  spec.length_x = 12.0;
  spec.length_y = 12.0;
  spec.pile_count = 2000;
  Simulation sim = build_scene(spec);
  // Slow collisions under this law are nearly elastic (e_n -> 1 as v_n -> 0),
  // so the last surface rattlers take a few tau to calm down.
  sim.run(30000);
  const PileSummary s = summarize(sim);
  EXPECT_LT(s.kinetic_energy_per_particle, 1e-4);

  // Bulk volume fraction, 2 d away from the base and from the free surface.
  const double lo = sim.base_surface() + 2.0;
  const double hi = sim.base_surface() + s.height - 2.0;
  ASSERT_GT(hi - lo, 4.0);
  double volume = 0.0;
  const Particles& p = sim.particles();
  for (std::size_t i = p.fixed_count; i < p.size(); ++i)
    volume += sphere_volume_between(p.position[i].z(), 0.5 * p.diameter[i], lo, hi);
  const double phi = volume / (sim.box().area() * (hi - lo));
  EXPECT_GT(phi, 0.58);
  EXPECT_LT(phi, 0.64);
  RecordProperty("bulk_volume_fraction", std::to_string(phi));
}

TEST(Scene, MonolayerLeavesNoHoleASphereCanPass) {
  Random random(5);
  Particles p;
  const PeriodicBox box{10.0, 7.0};
  add_monolayer_base(p, box, 0.0, random);
  EXPECT_LT(largest_base_hole(p, box, 0.02), kMonolayerCoverDistance + 0.02);
  // Glued spheres may touch but never overlap.
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = i + 1; j < p.size(); ++j)
      EXPECT_GE(box.separation(p.position[i], p.position[j]).norm(), 1.0 - 1e-12);
}

template <class F>
void expect_input_error(F f, const std::string& field) {
  try {
    f();
    ADD_FAILURE() << "no error for " << field;
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), field) << e.what();
  }
}

// Glued spheres may touch but never overlap.
void expect_no_overlap_among(const Particles& p, const PeriodicBox& box, std::size_t first) {
  for (std::size_t i = first; i < p.size(); ++i)
    for (std::size_t j = i + 1; j < p.size(); ++j)
      ASSERT_GE(box.separation(p.position[i], p.position[j]).norm(),
                0.5 * (p.diameter[i] + p.diameter[j]) - 1e-12)
          << i << " " << j;
}

TEST(Scene, SaturatedLayersOfOtherSizedSpheresLieOnThePlate) {
  for (double lambda : {0.5, 2.0}) {
    Random random(7);
    Particles p;
    const PeriodicBox box{12.0, 8.0};
    const double covered = add_sparse_base(p, box, 0.0, lambda, 0.0, random);
    std::size_t plate = 0;
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (p.position[i].z() < 0.0) {
        ++plate;
        ASSERT_EQ(p.diameter[i], kPlateSphereDiameter);
        EXPECT_DOUBLE_EQ(p.position[i].z() + 0.5 * kPlateSphereDiameter, -0.5 * lambda);
      } else {
        ASSERT_EQ(p.diameter[i], lambda);
      }
    }
    expect_no_overlap_among(p, box, plate);
    // Saturated: random addition stops near 0.547 (0.50-0.55 in so small a box).
    EXPECT_GT(covered, 0.49) << "lambda " << lambda;
    EXPECT_LT(covered, 0.56) << "lambda " << lambda;
    EXPECT_DOUBLE_EQ(base_surface_height(p, box), 0.5 * lambda) << "lambda " << lambda;
  }
}

TEST(Scene, SparseBaseCoversItsFractionOnAPlateNoSphereCanPass) {
  for (double fraction : {0.3, 0.45}) {
    Random random(11);
    Particles p;
    const PeriodicBox box{12.0, 8.0};
    const double covered = add_sparse_base(p, box, 0.0, 1.0, fraction, random);
    std::size_t plate = 0;
    double glued_area = 0.0;
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (p.diameter[i] == kPlateSphereDiameter) {
        ++plate;
        EXPECT_DOUBLE_EQ(p.position[i].z(), -0.75);  // tops at the glued spheres' bottoms
      } else {
        EXPECT_EQ(p.position[i].z(), 0.0);
        glued_area += 0.25 * M_PI * p.diameter[i] * p.diameter[i];
      }
    }
    EXPECT_EQ(plate, 24u * 16u);
    EXPECT_NEAR(glued_area / box.area(), covered, 1e-12);
    EXPECT_GE(covered, fraction);
    EXPECT_LT(covered, fraction + 0.01);  // stops at the first sphere past the target
    expect_no_overlap_among(p, box, plate);
    // Every point of the plate lies within sqrt(2)/2 spacing of a plate centre:
    // a pile sphere (contact distance 0.75 with it) cannot reach z = -0.75.
    Particles plate_only;
    for (std::size_t i = 0; i < plate; ++i)
      plate_only.add(p.position[i], Vec3::Zero(), Vec3::Zero(), p.diameter[i], p.mass[i], true, p.id[i]);
    EXPECT_LT(largest_base_hole(plate_only, box, 0.02), 0.5 * std::sqrt(2.0) * 0.5 + 0.02);
    // The surface is the glued layer's top, not the plate's.
    EXPECT_DOUBLE_EQ(base_surface_height(p, box), 0.5);
  }
  Random random(11);
  Particles p;
  expect_input_error(
      [&] {
        add_sparse_base(p, PeriodicBox{12.0, 8.0}, 0.0, 1.0, 0.6, random);
      },
      "base_area_fraction");
}

TEST(SceneInput, ThePlatesSmallSpheresSetNoTimeStepLimit) {
  // The fast preset's step is above the limit of two plate-sized spheres
  // (0.0014 tau) but the plate is fixed: only mobile spheres' contacts count.
  SceneSpec spec = small_scene(BaseKind::sparse);
  spec.pile_count = 100;
  spec.engine.time_step = 0.0025;
  spec.engine.skin = 0.4;
  spec.settle_time = 0.5;
  spec.relax_time = 0.1;
  ASSERT_LT(largest_time_step(spec.engine.contact, kPlateSphereDiameter, spec.engine.max_impact_speed),
            0.0025);
  Simulation sim = build_scene(spec);
  sim.run(100);
  EXPECT_EQ(sim.particles().size() - sim.particles().fixed_count, 100u);
  // A mobile sphere as small as the plate's does set it.
  Particles p = sim.particles();
  p.diameter.back() = kPlateSphereDiameter;
  expect_input_error([&] { Simulation(p, sim.box(), spec.engine, 0.0); }, "time_step");
}

struct BaseCase {
  BaseKind kind;
  double lambda;
};

class NoFallThrough : public ::testing::TestWithParam<std::tuple<BaseCase, double>> {};

TEST_P(NoFallThrough, NoMobileParticleEndsBelowTheBase) {
  const BaseCase base = std::get<0>(GetParam());
  SceneSpec spec = small_scene(base.kind);
  spec.base_diameter = base.lambda;
  if (base.lambda > 1.0) spec.length_y = 7.0;  // three neighbour cells of d_max + skin
  spec.pile_count = 300;
  spec.settle_time = 1.0;
  spec.relax_time = 0.1;
  spec.settle_damping_factor = 10.0;
  spec.tilt_deg = std::get<1>(GetParam());
  Simulation sim = build_scene(spec);
  double lowest_base_centre = INFINITY;
  const Particles& p = sim.particles();
  for (std::size_t i = 0; i < p.fixed_count; ++i)
    lowest_base_centre = std::min(lowest_base_centre, p.position[i].z());
  for (int chunk = 0; chunk < 10; ++chunk) {
    sim.run(2000);
    for (std::size_t i = p.fixed_count; i < p.size(); ++i)
      ASSERT_GT(p.position[i].z(), lowest_base_centre) << "particle " << p.id[i] << " at t = " << sim.time();
  }
}

INSTANTIATE_TEST_SUITE_P(
    BasesAndAngles, NoFallThrough,
    ::testing::Combine(::testing::Values(BaseCase{BaseKind::monolayer, 1.0}, BaseCase{BaseKind::slab, 1.0},
                                         BaseCase{BaseKind::sparse, 1.0}, BaseCase{BaseKind::sparse, 2.0},
                                         BaseCase{BaseKind::monolayer, 0.5},
                                         BaseCase{BaseKind::monolayer, 2.0}),
                       ::testing::Values(0.0, 30.0, 60.0, 89.0)));

TEST(SceneInput, BadValuesAreRefusedNamingTheField) {
  auto with = [](auto change) {
    SceneSpec s = small_scene(BaseKind::monolayer);
    change(s);
    return [s] { validate(s); };
  };
  expect_input_error(with([](SceneSpec& s) { s.pile_count = 0; }), "N");
  expect_input_error(with([](SceneSpec& s) { s.pile_count = -5; }), "N");
  expect_input_error(with([](SceneSpec& s) { s.tilt_deg = -1.0; }), "tilt_deg");
  expect_input_error(with([](SceneSpec& s) { s.tilt_deg = 90.0; }), "tilt_deg");
  expect_input_error(with([](SceneSpec& s) { s.tilt_deg = 120.0; }), "tilt_deg");
  expect_input_error(with([](SceneSpec& s) { s.tilt_deg = NAN; }), "tilt_deg");
  expect_input_error(with([](SceneSpec& s) { s.length_x = 3.0; }), "length_x");
  expect_input_error(with([](SceneSpec& s) { s.length_y = 2.0; }), "length_y");
  expect_input_error(with([](SceneSpec& s) { s.engine.time_step = 1.0; }), "time_step");
  expect_input_error(with([](SceneSpec& s) { s.engine.time_step = 0.0; }), "time_step");
  expect_input_error(with([](SceneSpec& s) { s.engine.contact.k_n = -2e5; }), "k_n");
  expect_input_error(with([](SceneSpec& s) { s.engine.contact.k_t = -1.0; }), "k_t");
  expect_input_error(with([](SceneSpec& s) { s.engine.contact.gamma_n = -1.0; }), "gamma_n");
  expect_input_error(with([](SceneSpec& s) { s.engine.contact.mu = -0.5; }), "mu");
  expect_input_error(with([](SceneSpec& s) { s.polydispersity = 0.5; }), "polydispersity");
  expect_input_error([] { parse_base_kind("velvet"); }, "base");
  // Absurd but finite values get errors that name them, not what they break.
  expect_input_error(with([](SceneSpec& s) { s.length_x = 1e18; }), "length_x");
  expect_input_error(with([](SceneSpec& s) { s.length_x = 1e300; }), "length_x");
  expect_input_error(with([](SceneSpec& s) { s.length_y = 2e4; }), "length_y");
  expect_input_error(with([](SceneSpec& s) {
                       s.length_x = 5000.0;
                       s.length_y = 5000.0;
                     }),
                     "length_x");
  expect_input_error(with([](SceneSpec& s) { s.engine.max_impact_speed = 1e308; }), "max_impact_speed");
  expect_input_error(with([](SceneSpec& s) { s.engine.max_impact_speed = 0.0; }), "max_impact_speed");
  expect_input_error(with([](SceneSpec& s) { s.base_diameter = 0.4; }), "base_diameter");
  expect_input_error(with([](SceneSpec& s) { s.base_diameter = 2.5; }), "base_diameter");
  expect_input_error(with([](SceneSpec& s) { s.base_diameter = NAN; }), "base_diameter");
  expect_input_error(with([](SceneSpec& s) {
                       s.base = BaseKind::slab;
                       s.base_diameter = 2.0;
                     }),
                     "base_diameter");
  expect_input_error(with([](SceneSpec& s) { s.base_area_fraction = 0.0; }), "base_area_fraction");
  expect_input_error(with([](SceneSpec& s) { s.base_area_fraction = 0.6; }), "base_area_fraction");
}

TEST(SceneInput, TimeStepLimitFollowsTheContactStiffness) {
  ContactParameters c;
  const double dt_paper = stable_time_step(c, 1.0, 10.0);
  EXPECT_GT(dt_paper, 1e-4) << "the paper's step must be accepted";
  EXPECT_LT(dt_paper, 1e-2);
  c.k_n *= 100.0;  // omega ~ k_n^(2/5) at fixed impact speed: dt_max falls by 100^(2/5)
  EXPECT_NEAR(stable_time_step(c, 1.0, 10.0) / dt_paper, std::pow(100.0, -0.4), 0.02);
}

TEST(SimulationInput, OverlapBeyondTheLimitStopsNamingStepAndParticle) {
  Particles p;
  p.add(Vec3(5.0, 5.0, 5.0), Vec3::Zero(), Vec3::Zero(), 1.0, 1.0, false, 0);
  p.add(Vec3(5.8, 5.0, 5.0), Vec3::Zero(), Vec3::Zero(), 1.0, 1.0, false, 1);
  try {
    Simulation sim(p, PeriodicBox{10.0, 10.0}, EngineParameters{}, 0.0);
    FAIL() << "an overlap of 0.2 d must be refused";
  } catch (const IntegrationError& e) {
    EXPECT_EQ(e.step(), 0);
    EXPECT_TRUE(e.particle_id() == 0 || e.particle_id() == 1);
  }
}

// The check compares the overlap with the smaller diameter of each pair:
// the worst pair here is not the one with the largest overlap.
TEST(SimulationInput, TheOverlapReportNamesTheWorstPairRelativeToItsSmallerSphere) {
  Particles p;
  auto add = [&](double x, double d) {
    p.add(Vec3(x, 5.0, 5.0), Vec3::Zero(), Vec3::Zero(), d, d * d * d, false, static_cast<int>(p.size()));
  };
  add(1.0, 1.0), add(1.88, 1.0);  // overlap 0.12 d
  add(4.0, 1.2), add(4.86, 0.8);  // overlap 0.14: 0.175 of the smaller sphere
  add(7.0, 1.0), add(7.85, 1.0);  // overlap 0.15 d, the largest
  try {
    Simulation sim(p, PeriodicBox{10.0, 10.0}, EngineParameters{}, 0.0);
    FAIL() << "overlaps beyond 0.1 d must be refused";
  } catch (const IntegrationError& e) {
    EXPECT_TRUE(e.particle_id() == 2 || e.particle_id() == 3) << e.what();
    EXPECT_NE(std::string(e.what()).find("overlap 0.175"), std::string::npos) << e.what();
  }
}

TEST(SimulationInput, RunawayParticleStopsTheRun) {
  Particles p;
  p.add(Vec3(5.0, 5.0, 5.0), Vec3(1e300, 0.0, 0.0), Vec3::Zero(), 1.0, 1.0, false, 0);
  p.add(Vec3(2.0, 2.0, 5.0), Vec3::Zero(), Vec3::Zero(), 1.0, 1.0, false, 1);
  Simulation sim(p, PeriodicBox{10.0, 10.0}, EngineParameters{}, 0.0);
  try {
    sim.run(10);
    FAIL();
  } catch (const IntegrationError& e) {
    EXPECT_EQ(e.step(), 1);
    EXPECT_EQ(e.particle_id(), 0);
  }
}

TEST(SimulationInput, NonFiniteStateAndBadTiltAreRefused) {
  Particles p;
  p.add(Vec3(5.0, 5.0, NAN), Vec3::Zero(), Vec3::Zero(), 1.0, 1.0, false, 0);
  expect_input_error([&] { Simulation(p, PeriodicBox{10.0, 10.0}, EngineParameters{}, 0.0); }, "position");
  Particles empty;
  expect_input_error([&] { Simulation(empty, PeriodicBox{10.0, 10.0}, EngineParameters{}, 0.0); }, "N");
  Particles one;
  one.add(Vec3(5.0, 5.0, 5.0), Vec3::Zero(), Vec3::Zero(), 1.0, 1.0, false, 0);
  Simulation sim(one, PeriodicBox{10.0, 10.0}, EngineParameters{}, 10.0);
  expect_input_error([&] { sim.set_tilt_deg(95.0); }, "tilt_deg");
  EXPECT_EQ(sim.tilt_deg(), 10.0) << "a refused tilt leaves the old one";
  // A state (a checkpoint, a data file) with an absurd box is refused before any allocation.
  expect_input_error([&] { Simulation(one, PeriodicBox{1e18, 10.0}, EngineParameters{}, 0.0); }, "length_x");
  expect_input_error([&] { Simulation(one, PeriodicBox{10.0, 1e300}, EngineParameters{}, 0.0); }, "length_y");
}

// The drag while settling acts on the preparation alone: a bad value is
// refused by name, and with one the preparation ends at rest (none leaves
// the scene as it was: Scene.ASeedBuildsTheSameSceneWithAnyCompiler).
TEST(Scene, ADragWhileSettlingIsNamedWhenBadAndEndsThePreparationAtRest) {
  for (double bad : {-1.0, std::nan(""), 1e4}) {
    SceneSpec spec = small_scene(BaseKind::slab);
    spec.settle_drag = bad;
    expect_input_error([&] { build_scene(spec); }, "settle_drag");
  }
  SceneSpec spec = small_scene(BaseKind::slab);
  spec.relax_time = 0.1;
  spec.settle_time = 20.0;  // the drag slows the fall (to 1 sqrt(g d) at most), so it needs longer
  spec.settle_drag = 1.0;
  const Simulation dragged = build_scene(spec);
  EXPECT_LT(summarize(dragged).kinetic_energy_per_particle, 1e-4);
  spec.settle_drag = 0.0;
  const Simulation plain = build_scene(spec);
  EXPECT_NE(plain.particles().position, dragged.particles().position);
}

}  // namespace
}  // namespace chute
