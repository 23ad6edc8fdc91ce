#pragma once
// How a chute's periodic box is shared among MPI ranks: a grid of
// count_x x count_y equal domains in x and y, rank = ix + count_x * iy.
// Each particle (mobile or fixed) belongs to the domain its wrapped
// position lies in; it is also held, as a ghost, by every other rank whose
// domain lies closer than the halo (periodic distance in x and y).
#include <string>
#include <vector>

#include "chute/box.hpp"
#include "chute/vec3.hpp"

namespace chute::mpi {

class DomainGrid {
 public:
  // `count_x` x `count_y` domains over `box`; InputError (field "ranks")
  // unless both are at least 1.
  DomainGrid(const PeriodicBox& box, int count_x, int count_y);
  // The grid for `ranks` ranks that cuts the least length of the box's
  // area (the halo's volume is proportional to it), the cuts across x
  // preferred on a tie: the flow is along x, and domains long in y keep the
  // particles that migrate few.
  static DomainGrid for_ranks(const PeriodicBox& box, int ranks);
  // "KxM" (for example "2x1"): count_x = K, count_y = M.
  static DomainGrid parse(const PeriodicBox& box, const std::string& text);

  int count_x() const { return count_x_; }
  int count_y() const { return count_y_; }
  int ranks() const { return count_x_ * count_y_; }
  // The region whose particles one rank holds, its own and its ghosts: its
  // domain widened by `halo` on each side that is cut (at most the whole
  // box along an axis). For a pile of even density it holds that fraction
  // of the box's particles (admission's per-rank memory,
  // server/chuted/admission.cpp).
  PeriodicBox held_region(double halo) const;

  // The rank whose domain holds r (x and y wrapped into [0, L)).
  int owner(const Vec3& r) const;
  // Every rank whose domain is closer than `halo` to r, the owner included,
  // in increasing rank order (appended to `out` after clearing it).
  void ranks_near(const Vec3& r, double halo, std::vector<int>& out) const;

 private:
  // Domain boundaries: domain i of n spans [bound(i), bound(i + 1)).
  static double bound(int i, int n, double length) { return length * i / n; }
  static int index_of(double x, int n, double length);
  // Periodic distance from x to domain i of n along an axis of `length`.
  static double distance_to(double x, int i, int n, double length);

  PeriodicBox box_;
  int count_x_ = 1;
  int count_y_ = 1;
};

}  // namespace chute::mpi
