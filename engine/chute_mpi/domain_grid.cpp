#include "chute_mpi/domain_grid.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "chute/errors.hpp"

namespace chute::mpi {

DomainGrid::DomainGrid(const PeriodicBox& box, int count_x, int count_y)
    : box_(box), count_x_(count_x), count_y_(count_y) {
  if (count_x < 1 || count_y < 1)
    throw InputError("ranks", "a domain grid needs at least 1 x 1 domains, got " + std::to_string(count_x) +
                                  "x" + std::to_string(count_y));
}

DomainGrid DomainGrid::for_ranks(const PeriodicBox& box, int ranks) {
  if (ranks < 1) throw InputError("ranks", "needs at least one rank, got " + std::to_string(ranks));
  int best_x = ranks;
  double best_cut = std::numeric_limits<double>::infinity();
  for (int nx = ranks; nx >= 1; --nx) {
    if (ranks % nx != 0) continue;
    const int ny = ranks / nx;
    // A cut across x is a plane of area L_y (times the height), one per domain boundary.
    const double cut = (nx > 1 ? nx * box.length_y : 0.0) + (ny > 1 ? ny * box.length_x : 0.0);
    if (cut < best_cut) {
      best_cut = cut;
      best_x = nx;
    }
  }
  return DomainGrid(box, best_x, ranks / best_x);
}

DomainGrid DomainGrid::parse(const PeriodicBox& box, const std::string& text) {
  const std::size_t x = text.find('x');
  try {
    std::size_t used_x = 0, used_y = 0;
    if (x == std::string::npos) throw std::invalid_argument("no x");
    const int nx = std::stoi(text.substr(0, x), &used_x);
    const int ny = std::stoi(text.substr(x + 1), &used_y);
    if (used_x != x || used_y != text.size() - x - 1) throw std::invalid_argument("trailing text");
    return DomainGrid(box, nx, ny);
  } catch (const std::logic_error&) {
    throw InputError("domains", "expected KxM (for example 2x1), got '" + text + "'");
  }
}

int DomainGrid::index_of(double x, int n, double length) {
  int i = std::clamp(static_cast<int>(x * n / length), 0, n - 1);
  // The boundaries decide, not the rounding of x n / L.
  while (i > 0 && x < bound(i, n, length)) --i;
  while (i < n - 1 && x >= bound(i + 1, n, length)) ++i;
  return i;
}

double DomainGrid::distance_to(double x, int i, int n, double length) {
  const double low = bound(i, n, length), high = bound(i + 1, n, length);
  if (x >= low && x < high) return 0.0;
  // Distances up to the domain's start and down to its end, around the period.
  const double up = std::fmod(low - x + length, length);
  const double down = std::fmod(x - high + length, length);
  return std::min(up, down);
}

int DomainGrid::owner(const Vec3& r) const {
  return index_of(r.x(), count_x_, box_.length_x) + count_x_ * index_of(r.y(), count_y_, box_.length_y);
}

void DomainGrid::ranks_near(const Vec3& r, double halo, std::vector<int>& out) const {
  out.clear();
  for (int iy = 0; iy < count_y_; ++iy) {
    if (!(distance_to(r.y(), iy, count_y_, box_.length_y) < halo)) continue;
    for (int ix = 0; ix < count_x_; ++ix)
      if (distance_to(r.x(), ix, count_x_, box_.length_x) < halo) out.push_back(ix + count_x_ * iy);
  }
}

PeriodicBox DomainGrid::held_region(double halo) const {
  // Along an axis cut into n domains: 1 / n of its length, and the halo on either side.
  const auto along = [halo](int n, double length) {
    return n > 1 ? std::min(length, length / n + 2.0 * halo) : length;
  };
  return PeriodicBox{along(count_x_, box_.length_x), along(count_y_, box_.length_y)};
}

}  // namespace chute::mpi
