#include "chute/rough_base.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace chute {

double draw_diameter(Random& random, double polydispersity) {
  if (polydispersity == 0.0) return 1.0;
  return random.uniform(1.0 - polydispersity, 1.0 + polydispersity);
}

namespace {

// A 2D periodic grid of the base's centres for nearest-neighbour queries.
class PlaneGrid {
 public:
  PlaneGrid(const PeriodicBox& box, double cell) : box_(box) {
    nx_ = std::max<std::size_t>(1, static_cast<std::size_t>(box.length_x / cell));
    ny_ = std::max<std::size_t>(1, static_cast<std::size_t>(box.length_y / cell));
    cells_.resize(nx_ * ny_);
  }
  void insert(std::size_t index, const Vec3& r) { cells_[cell(r)].push_back(index); }

  // Calls f(index) for every entry within one cell of r.
  template <class F>
  void for_near(const Vec3& r, F f) const {
    const std::size_t c = cell(r);
    const std::size_t cx = c % nx_, cy = c / nx_;
    const std::size_t reach_x = std::min<std::size_t>(1, (nx_ - 1) / 2);
    const std::size_t reach_y = std::min<std::size_t>(1, (ny_ - 1) / 2);
    for (std::size_t oy = ny_ - reach_y; oy <= ny_ + reach_y; ++oy)
      for (std::size_t ox = nx_ - reach_x; ox <= nx_ + reach_x; ++ox)
        for (std::size_t k : cells_[((cy + oy) % ny_) * nx_ + (cx + ox) % nx_]) f(k);
  }

 private:
  std::size_t cell(const Vec3& r) const {
    const auto cx =
        std::min(nx_ - 1, static_cast<std::size_t>(r.x() / box_.length_x * static_cast<double>(nx_)));
    const auto cy =
        std::min(ny_ - 1, static_cast<std::size_t>(r.y() / box_.length_y * static_cast<double>(ny_)));
    return cy * nx_ + cx;
  }
  PeriodicBox box_;
  std::size_t nx_, ny_;
  std::vector<std::vector<std::size_t>> cells_;
};

Vec3 in_plane(const PeriodicBox& box, const Vec3& a, const Vec3& b) {
  Vec3 s = box.separation(a, b);
  s.z() = 0.0;
  return s;
}

}  // namespace

void add_monolayer_base(Particles& particles, const PeriodicBox& box, double polydispersity, Random& random) {
  const double d_max = 1.0 + polydispersity;
  PlaneGrid grid(box, d_max);
  std::vector<Vec3> centre;
  std::vector<double> diameter;
  auto accept = [&](const Vec3& r, double d) {
    grid.insert(centre.size(), r);
    centre.push_back(r);
    diameter.push_back(d);
  };
  auto fits = [&](const Vec3& r, double d) {
    bool ok = true;
    grid.for_near(r, [&](std::size_t k) {
      const double reach = 0.5 * (d + diameter[k]);
      if (in_plane(box, r, centre[k]).squaredNorm() < reach * reach) ok = false;
    });
    return ok;
  };

  // Random sequential addition: many random tries, then a sweep of a fine
  // lattice of candidate points in random order until nothing more fits.
  const double area = box.area();
  const auto tries = static_cast<std::size_t>(60.0 * area);
  double d_next = draw_diameter(random, polydispersity);
  for (std::size_t t = 0; t < tries; ++t) {
    const Vec3 r(random.uniform(0.0, box.length_x), random.uniform(0.0, box.length_y), 0.0);
    if (fits(r, d_next)) {
      accept(r, d_next);
      d_next = draw_diameter(random, polydispersity);
    }
  }
  const double spacing = 0.05;
  const auto gx = static_cast<std::size_t>(std::ceil(box.length_x / spacing));
  const auto gy = static_cast<std::size_t>(std::ceil(box.length_y / spacing));
  std::vector<std::size_t> lattice(gx * gy);
  for (std::size_t k = 0; k < lattice.size(); ++k) lattice[k] = k;
  for (std::size_t k = lattice.size(); k > 1; --k)  // Fisher-Yates with our own generator
    std::swap(lattice[k - 1], lattice[static_cast<std::size_t>(random.next_u64() % k)]);
  auto lattice_point = [&](std::size_t k) {
    return Vec3((static_cast<double>(k % gx) + 0.5) * box.length_x / static_cast<double>(gx),
                (static_cast<double>(k / gx) + 0.5) * box.length_y / static_cast<double>(gy), 0.0);
  };
  for (std::size_t k : lattice) {
    const Vec3 r = lattice_point(k);
    if (fits(r, d_next)) {
      accept(r, d_next);
      d_next = draw_diameter(random, polydispersity);
    }
  }
  // Holes: points farther than the cover distance from every centre get a
  // sphere, lowered so that it touches but does not overlap its neighbours.
  for (std::size_t k : lattice) {
    Vec3 r = lattice_point(k);
    const double d = d_next;
    bool covered = false;
    double z = 0.0;
    grid.for_near(r, [&](std::size_t q) {
      const double contact = 0.5 * (d + diameter[q]);
      const double rho2 = in_plane(box, r, centre[q]).squaredNorm();
      if (rho2 < std::pow(kMonolayerCoverDistance * contact, 2)) covered = true;
      if (rho2 < contact * contact) z = std::min(z, centre[q].z() - std::sqrt(contact * contact - rho2));
    });
    if (covered) continue;
    r.z() = z;
    accept(r, d);
    d_next = draw_diameter(random, polydispersity);
  }

  auto next_id = static_cast<std::int32_t>(particles.size());
  for (std::size_t k = 0; k < centre.size(); ++k)
    particles.add(centre[k], Vec3::Zero(), Vec3::Zero(), diameter[k], sphere_mass(diameter[k]), true,
                  next_id++);
}

double largest_base_hole(const Particles& particles, const PeriodicBox& box, double spacing) {
  double worst = 0.0;
  const auto gx = static_cast<std::size_t>(std::ceil(box.length_x / spacing));
  const auto gy = static_cast<std::size_t>(std::ceil(box.length_y / spacing));
  for (std::size_t iy = 0; iy < gy; ++iy) {
    for (std::size_t ix = 0; ix < gx; ++ix) {
      const Vec3 p((static_cast<double>(ix) + 0.5) * spacing, (static_cast<double>(iy) + 0.5) * spacing, 0.0);
      double nearest = INFINITY;
      for (std::size_t i = 0; i < particles.fixed_count; ++i)
        nearest = std::min(nearest, in_plane(box, p, particles.position[i]).squaredNorm());
      worst = std::max(worst, nearest);
    }
  }
  return std::sqrt(worst);
}

double base_surface_height(const Particles& particles, const PeriodicBox& box) {
  if (particles.fixed_count == 0) return 0.0;
  PlaneGrid grid(box, 1.0);
  for (std::size_t i = 0; i < particles.fixed_count; ++i) grid.insert(i, particles.position[i]);
  double sum = 0.0;
  std::size_t exposed = 0;
  for (std::size_t k = 0; k < particles.fixed_count; ++k) {
    const Vec3& rk = particles.position[k];
    const double half_k = 0.5 * particles.diameter[k];
    bool covered = false;
    grid.for_near(rk, [&](std::size_t j) {
      const double reach = 0.5 * (half_k + 0.5 * particles.diameter[j]);
      if (particles.position[j].z() > rk.z() &&
          in_plane(box, rk, particles.position[j]).squaredNorm() < reach * reach)
        covered = true;
    });
    if (covered) continue;
    sum += rk.z() + half_k;
    ++exposed;
  }
  return sum / static_cast<double>(exposed);
}

}  // namespace chute
