// The Verlet list against an O(N^2) search over all pairs with the minimum
// image, for random dense configurations that straddle the periodic edges.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>
#include <utility>

#include "chute/accuracy.hpp"
#include "chute/cell_grid.hpp"
#include "chute/errors.hpp"
#include "chute/list_validity.hpp"
#include "chute/neighbour_list.hpp"
#include "chute/random.hpp"
#include "chute/scene.hpp"
#include "chute/simulation.hpp"
#include "small_pile.hpp"
#include "test_util.hpp"

namespace chute {
namespace {

Particles random_particles(const PeriodicBox& box, std::size_t fixed, std::size_t mobile, double height,
                           double polydispersity, std::uint64_t seed) {
  Random random(seed);
  Particles p;
  std::int32_t id = 0;
  for (std::size_t k = 0; k < fixed + mobile; ++k) {
    const Vec3 r(random.uniform(0.0, box.length_x), random.uniform(0.0, box.length_y),
                 random.uniform(0.0, height));
    const double d = 1.0 + polydispersity * random.uniform(-1.0, 1.0);
    p.add(r, Vec3::Zero(), Vec3::Zero(), d, d * d * d, k < fixed, id++);
  }
  return p;
}

using PairSet = std::set<std::pair<std::int32_t, std::int32_t>>;

PairSet brute_force_pairs(const Particles& p, const PeriodicBox& box, double skin) {
  PairSet pairs;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      if (p.is_fixed(i) && p.is_fixed(j)) continue;
      const double reach = 0.5 * (p.diameter[i] + p.diameter[j]) + skin;
      if (box.separation(p.position[i], p.position[j]).squaredNorm() < reach * reach)
        pairs.emplace(std::min(p.id[i], p.id[j]), std::max(p.id[i], p.id[j]));
    }
  return pairs;
}

PairSet listed_pairs(const Particles& p, const NeighbourList& list) {
  PairSet pairs;
  for (std::size_t k = 0; k < list.pair_count(); ++k) {
    const std::int32_t a = p.id[list.first[k]], b = p.id[list.second[k]];
    EXPECT_LT(a, b) << "first must be the lower id";
    EXPECT_TRUE(pairs.emplace(a, b).second) << "pair listed twice: " << a << ", " << b;
  }
  return pairs;
}

struct Case {
  double lx, ly, height;
  std::size_t fixed, mobile;
  double polydispersity;
};

class NeighbourListVsBruteForce : public ::testing::TestWithParam<Case> {};

TEST_P(NeighbourListVsBruteForce, FindsExactlyTheSamePairs) {
  const Case c = GetParam();
  const PeriodicBox box{c.lx, c.ly};
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    const Particles p = random_particles(box, c.fixed, c.mobile, c.height, c.polydispersity, seed);
    NeighbourList list(0.15);
    list.build(p, box, {});
    const PairSet expected = brute_force_pairs(p, box, 0.15);
    EXPECT_FALSE(expected.empty());
    EXPECT_EQ(listed_pairs(p, list), expected) << "seed " << seed;
  }
}

INSTANTIATE_TEST_SUITE_P(
    Boxes, NeighbourListVsBruteForce,
    ::testing::Values(Case{20.0, 10.0, 6.0, 100, 900, 0.0},
                      Case{3.6, 3.6, 10.0, 0, 300, 0.0},  // 3 cells: the smallest box
                      Case{7.3, 4.1, 5.0, 40, 400, 0.2},  // polydisperse
                      // Above kParallelMinimum: the search runs in blocks, joined in order.
                      Case{24.0, 12.0, 8.0, 300, 2700, 0.1}));

TEST(NeighbourList, IncidenceRowsAreSortedByPartnerIdAndCoverEveryPair) {
  const PeriodicBox box{10.0, 10.0};
  const Particles p = random_particles(box, 0, 800, 8.0, 0.0, 7);
  NeighbourList list(0.2);
  list.build(p, box, {});
  std::vector<int> seen(list.pair_count(), 0);
  for (std::size_t i = 0; i < p.size(); ++i) {
    std::int32_t previous = -1;
    for (std::uint32_t e = list.incidence_start[i]; e < list.incidence_start[i + 1]; ++e) {
      const std::int32_t entry = list.incidence[e];
      const auto k = static_cast<std::size_t>(entry >= 0 ? entry : -entry - 1);
      ++seen[k];
      EXPECT_EQ(entry >= 0 ? list.first[k] : list.second[k], i);
      const std::int32_t partner = p.id[entry >= 0 ? list.second[k] : list.first[k]];
      EXPECT_GT(partner, previous);
      previous = partner;
    }
  }
  for (int s : seen) EXPECT_EQ(s, 2);
}

TEST(NeighbourList, HistorySurvivesRebuildAfterStorageReorder) {
  const PeriodicBox box{10.0, 10.0};
  Particles p = random_particles(box, 0, 600, 6.0, 0.0, 3);
  NeighbourList list(0.2);
  list.build(p, box, {});
  ASSERT_GT(list.pair_count(), 0u);
  for (std::size_t k = 0; k < list.pair_count(); ++k) {
    list.tangential_displacement[k] = Vec3(p.id[list.first[k]], p.id[list.second[k]], 0.5);
  }
  const std::vector<ContactHistory> saved = list.contacts(p);
  std::vector<std::size_t> reversed(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) reversed[i] = p.size() - 1 - i;
  p.permute(reversed);
  NeighbourList rebuilt(0.2);
  rebuilt.build(p, box, saved);
  ASSERT_EQ(rebuilt.pair_count(), list.pair_count());
  for (std::size_t k = 0; k < rebuilt.pair_count(); ++k) {
    const Vec3 expected(p.id[rebuilt.first[k]], p.id[rebuilt.second[k]], 0.5);
    EXPECT_EQ(rebuilt.tangential_displacement[k], expected);
  }
}

// The largest |d_i - d_j| over pairs of particles less than `reach` apart in
// height now, by a search over all pairs (d: displacement since `before`,
// unwrapped by the image counts).
double brute_force_relative_displacement(const Particles& before, const Particles& now,
                                         const PeriodicBox& box, double reach) {
  auto displacement = [&](std::size_t i) {
    return Vec3(
        now.position[i].x() - before.position[i].x() + (now.image_x[i] - before.image_x[i]) * box.length_x,
        now.position[i].y() - before.position[i].y() + (now.image_y[i] - before.image_y[i]) * box.length_y,
        now.position[i].z() - before.position[i].z());
  };
  double largest = 0.0;
  for (std::size_t i = 0; i < now.size(); ++i)
    for (std::size_t j = i + 1; j < now.size(); ++j)
      if (std::abs(now.position[i].z() - now.position[j].z()) < reach)
        largest = std::max(largest, (displacement(i) - displacement(j)).norm());
  return largest;
}

// Moves the mobile particles by `shift(z)` plus a random jiggle of up to
// `jiggle` per axis, wrapping them into the box.
template <class Shift>
void displace(Particles& p, const PeriodicBox& box, Shift shift, double jiggle, Random& random) {
  for (std::size_t i = p.fixed_count; i < p.size(); ++i) {
    Vec3 d = shift(p.position[i].z());
    for (int a = 0; a < 3; ++a) d[a] += jiggle * random.uniform(-1.0, 1.0);
    p.position[i] += d;
    box.wrap(p.position[i], p.image_x[i], p.image_y[i]);
  }
}

double bound_after(const Particles& built, const Particles& now, const PeriodicBox& box, int threads) {
  ListValidity validity;
  validity.reset(built, box, 1.0);
  validity.prepare(threads);
  for (int t = 0; t < threads; ++t) validity.start(t);
  for (std::size_t i = now.fixed_count; i < now.size(); ++i)
    validity.note(static_cast<int>(i % static_cast<std::size_t>(threads)), i, now.position[i], now.image_x[i],
                  now.image_y[i]);
  validity.finish(threads);
  return validity.relative_displacement_bound();
}

// A base of fixed spheres in z < 1 under mobile ones in [1, height).
Particles pile_on_base(const PeriodicBox& box, std::size_t fixed, std::size_t mobile, double height,
                       std::uint64_t seed) {
  Particles base = random_particles(box, fixed, 0, 1.0, 0.0, seed);
  Particles pile = random_particles(box, 0, mobile, height - 1.0, 0.0, seed + 1);
  Particles p;
  std::int32_t id = 0;
  for (const Particles* part : {&base, &pile})
    for (std::size_t i = 0; i < part->size(); ++i)
      p.add(part->position[i] + Vec3(0.0, 0.0, part == &pile ? 1.0 : 0.0), Vec3::Zero(), Vec3::Zero(), 1.0,
            1.0, part == &base, id++);
  return p;
}

// The bound against the search over all pairs: never below it, whatever the
// motion; zero for a rigid translation (however far, across the periodic
// edges); far below the usual rule's bound for a shear flow over a base
// (about the shear across a few layers, not the flow speed); and the same
// for any number of threads taking the particles.
TEST(ListValidity, BoundsTheRelativeDisplacementOfParticlesThatMayMeet) {
  const PeriodicBox box{12.0, 8.0};
  Random random(4);
  const Particles free = random_particles(box, 0, 600, 10.0, 0.0, 21);
  Particles translated = free;
  displace(
      translated, box, [](double) { return Vec3(37.3, -11.9, 0.0); }, 0.0, random);
  EXPECT_LT(bound_after(free, translated, box, 1), 1e-12);

  const double height = 12.0;
  const Particles built = pile_on_base(box, 100, 700, height, 22);
  struct Motion {
    double surface_speed, jiggle;
  };
  for (const Motion m : {Motion{2.0, 0.0}, Motion{8.0, 0.02}, Motion{0.0, 0.3}, Motion{40.0, 0.1}}) {
    // Bagnold's profile: zero at the base, the surface speed at the top.
    const auto bagnold = [&](double z) {
      const double depth = std::max(0.0, 1.0 - (z - 1.0) / (height - 1.0));
      return Vec3(m.surface_speed * (1.0 - std::pow(depth, 1.5)), 0.0, 0.0);
    };
    Particles now = built;
    displace(now, box, bagnold, m.jiggle, random);
    const double exact = brute_force_relative_displacement(built, now, box, 1.0);
    const double bound = bound_after(built, now, box, 1);
    const double usual = 2.0 * (m.surface_speed + std::sqrt(3.0) * m.jiggle);
    SCOPED_TRACE(::testing::Message() << "surface speed " << m.surface_speed << ", jiggle " << m.jiggle);
    EXPECT_GE(bound, exact);
    EXPECT_LE(bound, usual);
    EXPECT_EQ(bound, bound_after(built, now, box, 3)) << "the threads' boxes join exactly";
    if (m.surface_speed > 1.0) {
      EXPECT_LT(bound, 0.25 * usual) << "the mean flow costs little";
    }
  }
}

// The criterion in use, where it is tightest: a dense granular gas without
// gravity, whose particles meet head-on at up to twice the largest speed.
// Every pair that touches, found by a search over all pairs, must be in the
// list at every step, while the list is rebuilt many times.
TEST(NeighbourList, ACollidingGasNeverTouchesOutsideTheList) {
  const PeriodicBox box{12.0, 12.0};
  Random random(5);
  Particles p;
  std::int32_t id = 0;
  for (int ix = 0; ix < 9; ++ix)
    for (int iy = 0; iy < 9; ++iy)
      for (int iz = 0; iz < 6; ++iz) {
        const double d = 1.0 + 0.1 * random.uniform(-1.0, 1.0);
        const Vec3 r(1.3 * ix + 0.2, 1.3 * iy + 0.2, 1.3 * iz + 1.0);
        const Vec3 v(random.uniform(-2.0, 2.0), random.uniform(-2.0, 2.0), random.uniform(-2.0, 2.0));
        p.add(r, v, Vec3::Zero(), d, d * d * d, false, id++);
      }
  EngineParameters engine;
  engine.gravity = 0.0;
  Simulation sim(std::move(p), box, engine, 0.0);
  std::size_t touching_seen = 0;
  for (int step = 0; step < 3000; ++step) {
    sim.step();
    const Particles& now = sim.particles();
    const PairSet listed = listed_pairs(now, sim.neighbour_list());
    const PairSet touching = brute_force_pairs(now, box, 0.0);
    touching_seen += touching.size();
    for (const auto& pair : touching)
      ASSERT_TRUE(listed.count(pair)) << "pair (" << pair.first << ", " << pair.second
                                      << ") touches but is not listed, step " << sim.step_count();
  }
  EXPECT_GT(touching_seen, 3000u * 10u);  // collisions happen all along
  EXPECT_GT(sim.neighbour_list().build_count(), 20u);
}

// The criterion on what it is for: a pile flowing down a chute at `fast`,
// whose mean flow is fast and whose neighbours move together. Every pair
// that touches (found by a fresh list without skin, itself checked against
// the search over all pairs above) is in the list at every step, while the
// list is rebuilt less than half as often as the usual rule (twice the
// largest travel reaching the skin) would have rebuilt it.
TEST(NeighbourList, AFlowingChuteNeverTouchesOutsideTheListAndRebuildsRarely) {
  SceneSpec spec;
  spec.pile_count = 1200;
  spec.length_x = 12.0;
  spec.length_y = 8.0;
  spec.tilt_deg = 28.0;  // fast: the surface at several d per tau within the run
  spec.engine = with_accuracy(spec.engine, Accuracy::fast);
  Simulation sim = build_scene(spec);
  sim.run(4000);  // 10 tau: flowing
  const std::size_t builds_before = sim.neighbour_list().build_count();
  double usual_travel = 0.0;  // sum of dt max |v|
  const int steps = 3000;
  for (int step = 0; step < steps; ++step) {
    sim.step();
    const Particles& now = sim.particles();
    double largest_speed = 0.0;
    for (std::size_t i = now.fixed_count; i < now.size(); ++i)
      largest_speed = std::max(largest_speed, now.velocity[i].norm());
    usual_travel += sim.parameters().time_step * largest_speed;
    NeighbourList touching(0.0);
    touching.build(now, sim.box(), {});
    const PairSet listed = listed_pairs(now, sim.neighbour_list());
    for (const auto& pair : listed_pairs(now, touching))
      ASSERT_TRUE(listed.count(pair)) << "pair (" << pair.first << ", " << pair.second
                                      << ") touches but is not listed, step " << sim.step_count();
  }
  const auto builds = static_cast<double>(sim.neighbour_list().build_count() - builds_before);
  const double usual_builds = usual_travel / (0.5 * sim.parameters().skin);
  EXPECT_GT(usual_builds, 30.0) << "the flow is too slow to tell";
  EXPECT_GE(builds, 2.0);
  EXPECT_LT(builds, usual_builds / 2.0);
  std::printf("list builds in %d steps: %.0f (the usual rule: about %.0f)\n", steps, builds, usual_builds);
}

TEST(CellGrid, RefusesABoxNarrowerThanThreeCells) {
  EXPECT_THROW(CellGrid::check_box(PeriodicBox{3.0, 10.0}, 1.1), InputError);
  try {
    CellGrid::check_box(PeriodicBox{10.0, 2.0}, 1.1);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "length_y");
  }
}

// What lets the engine store its particles in any order it likes (its
// spatial sort, or another): a run handed the same particles in
// another storage order steps to the same bits, particle by particle.
TEST(Simulation, TheStepsDoNotDependOnTheStorageOrderItIsHanded) {
  SceneSpec spec = testing::small_pile(400, 8.0, 6.0);
  spec.tilt_deg = 28.0;
  spec.polydispersity = 0.1;
  Simulation original = build_scene(spec);
  original.run(300);
  SimulationState state = original.state();
  // Mobile particles reversed; the base (the first fixed_count) stays first.
  std::vector<std::size_t> order(state.particles.size());
  for (std::size_t i = 0; i < order.size(); ++i)
    order[i] =
        i < state.particles.fixed_count ? i : state.particles.size() - 1 - (i - state.particles.fixed_count);
  state.particles.permute(order);
  Simulation reordered = Simulation::restore(state);
  Simulation same = Simulation::restore(original.state());
  same.run(500);
  reordered.run(500);
  ASSERT_NE(testing::difference_by_id(same.particles(), original.particles()), "") << "the pile must move";
  EXPECT_EQ(testing::difference_by_id(same.particles(), reordered.particles()), "");
}

}  // namespace
}  // namespace chute
