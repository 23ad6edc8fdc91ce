// The Verlet list against an O(N^2) search over all pairs with the minimum
// image, for random dense configurations that straddle the periodic edges.
#include <gtest/gtest.h>

#include <set>
#include <utility>

#include "chute/cell_grid.hpp"
#include "chute/errors.hpp"
#include "chute/neighbour_list.hpp"
#include "chute/random.hpp"
#include "chute/simulation.hpp"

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

TEST(NeighbourList, RebuildIsDueOnceTheDisplacementBoundExceedsHalfTheSkin) {
  const PeriodicBox box{10.0, 10.0};
  Particles p = random_particles(box, 0, 100, 5.0, 0.0, 11);
  NeighbourList list(0.2);
  list.build(p, box, {});
  EXPECT_FALSE(list.needs_rebuild());
  list.add_largest_displacement(0.06);
  list.add_largest_displacement(0.039);  // 0.099: under half the skin
  EXPECT_FALSE(list.needs_rebuild());
  list.add_largest_displacement(0.002);
  EXPECT_TRUE(list.needs_rebuild());
  list.build(p, box, {});  // a build starts the bound afresh
  EXPECT_FALSE(list.needs_rebuild());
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

TEST(CellGrid, RefusesABoxNarrowerThanThreeCells) {
  EXPECT_THROW(CellGrid::check_box(PeriodicBox{3.0, 10.0}, 1.1), InputError);
  try {
    CellGrid::check_box(PeriodicBox{10.0, 2.0}, 1.1);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "length_y");
  }
}

}  // namespace
}  // namespace chute
