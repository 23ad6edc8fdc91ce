// The domain grid of a shared run (chute_mpi/domain_grid.hpp) against a
// direct reckoning: the owner's domain holds the point, and the ranks near
// a point are those whose domain rectangle lies within the halo of one of
// its periodic images; bad grids are refused naming the field.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

#include "chute/errors.hpp"
#include "chute_mpi/domain_grid.hpp"

namespace {

using chute::PeriodicBox;
using chute::Vec3;
using chute::mpi::DomainGrid;

// Distance from x to [low, high) over the images x - L, x, x + L.
double image_distance(double x, double low, double high, double length) {
  double best = 1e300;
  for (double image : {x - length, x, x + length})
    best = std::min(best, std::max({0.0, low - image, image - high}));
  return best;
}

TEST(DomainGrid, OwnerAndNearRanksAgreeWithADirectReckoning) {
  const PeriodicBox box{20.0, 10.0};
  std::mt19937_64 random(7);
  std::uniform_real_distribution<double> x(0.0, box.length_x), y(0.0, box.length_y);
  for (auto [nx, ny] : {std::pair{1, 1}, {2, 1}, {3, 1}, {4, 1}, {2, 2}, {1, 2}, {3, 3}, {7, 2}}) {
    const DomainGrid grid(box, nx, ny);
    ASSERT_EQ(grid.ranks(), nx * ny);
    std::vector<int> near;
    for (int k = 0; k < 2000; ++k) {
      const Vec3 r(x(random), y(random), 3.0);
      const double halo = k % 2 == 0 ? 1.05 : 2.7;
      const int owner = grid.owner(r);
      const int ix = owner % nx, iy = owner / nx;
      EXPECT_GE(r.x(), box.length_x * ix / nx);
      EXPECT_LT(r.x(), box.length_x * (ix + 1) / nx);
      EXPECT_GE(r.y(), box.length_y * iy / ny);
      EXPECT_LT(r.y(), box.length_y * (iy + 1) / ny);
      std::vector<int> expected;
      for (int jy = 0; jy < ny; ++jy)
        for (int jx = 0; jx < nx; ++jx)
          if (image_distance(r.x(), box.length_x * jx / nx, box.length_x * (jx + 1) / nx, box.length_x) <
                  halo &&
              image_distance(r.y(), box.length_y * jy / ny, box.length_y * (jy + 1) / ny, box.length_y) <
                  halo)
            expected.push_back(jx + nx * jy);
      std::sort(expected.begin(), expected.end());
      grid.ranks_near(r, halo, near);
      ASSERT_EQ(near, expected) << nx << "x" << ny << " at (" << r.x() << ", " << r.y() << ")";
      ASSERT_TRUE(std::binary_search(near.begin(), near.end(), owner));
    }
  }
}

TEST(DomainGrid, PointsOnABoundaryBelongToTheDomainAbove) {
  const DomainGrid grid(PeriodicBox{20.0, 10.0}, 4, 2);
  EXPECT_EQ(grid.owner(Vec3(5.0, 0.0, 0.0)), 1);
  EXPECT_EQ(grid.owner(Vec3(0.0, 5.0, 0.0)), 4);
  EXPECT_EQ(grid.owner(Vec3(std::nextafter(5.0, 0.0), 0.0, 0.0)), 0);
}

TEST(DomainGrid, TheChosenGridCutsTheLeast) {
  const PeriodicBox chute{20.0, 10.0};
  auto shape = [](const DomainGrid& g) { return std::pair{g.count_x(), g.count_y()}; };
  EXPECT_EQ(shape(DomainGrid::for_ranks(chute, 1)), (std::pair{1, 1}));
  EXPECT_EQ(shape(DomainGrid::for_ranks(chute, 2)),
            (std::pair{2, 1}));  // a cut across x is 10 long, across y 20
  EXPECT_EQ(shape(DomainGrid::for_ranks(chute, 4)), (std::pair{4, 1}));  // 40 against 2x2's 60
  EXPECT_EQ(shape(DomainGrid::for_ranks(PeriodicBox{100.0, 100.0}, 16)), (std::pair{4, 4}));
  EXPECT_EQ(shape(DomainGrid::for_ranks(PeriodicBox{10.0, 40.0}, 2)), (std::pair{1, 2}));
}

TEST(DomainGrid, BadGridsAreRefusedNamingTheField) {
  const PeriodicBox box{20.0, 10.0};
  for (const char* text : {"2", "2x", "x2", "0x1", "2x0", "-1x2", "2y1", "2x1x1", "2x1 ", ""}) {
    try {
      DomainGrid::parse(box, text);
      ADD_FAILURE() << "'" << text << "' was taken";
    } catch (const chute::InputError& e) {
      EXPECT_TRUE(e.field() == "domains" || e.field() == "ranks") << e.what();
    }
  }
  EXPECT_EQ(DomainGrid::parse(box, "3x2").ranks(), 6);
  EXPECT_THROW(DomainGrid::for_ranks(box, 0), chute::InputError);
}

}  // namespace
