#include "chute/rough_base.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "chute/errors.hpp"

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

// The centre of cell (ix, iy) of an nx x ny grid laid over the box, at height z.
Vec3 cell_centre(const PeriodicBox& box, std::size_t nx, std::size_t ny, std::size_t ix, std::size_t iy,
                 double z) {
  return Vec3((static_cast<double>(ix) + 0.5) * box.length_x / static_cast<double>(nx),
              (static_cast<double>(iy) + 0.5) * box.length_y / static_cast<double>(ny), z);
}

Vec3 in_plane(const PeriodicBox& box, const Vec3& a, const Vec3& b) {
  Vec3 s = box.separation(a, b);
  s.z() = 0.0;
  return s;
}

}  // namespace

namespace {

// Glued spheres in the plane z = 0 (and holes filled below it), built up by
// random sequential addition, with a grid for the overlap queries.
class GluedLayer {
 public:
  GluedLayer(const PeriodicBox& box, double polydispersity, double diameter, Random& random)
      : box_(box),
        polydispersity_(polydispersity),
        scale_(diameter),
        random_(random),
        grid_(box, diameter * (1.0 + polydispersity)),
        next_(draw()) {}

  double covered_fraction() const { return covered_area_ / box_.area(); }

  // Random sequential addition: many random tries, then a sweep of a fine
  // lattice of candidate points in random order until nothing more fits.
  // Stops early once the spheres cover `area_fraction` of the plane (0: never).
  void add_without_overlap(double area_fraction) {
    auto done = [&] { return area_fraction > 0.0 && covered_fraction() >= area_fraction; };
    const auto tries = static_cast<std::size_t>(60.0 * box_.area());
    for (std::size_t t = 0; t < tries && !done(); ++t) {
      // y drawn first, as GCC ordered the two draws when they were one call's
      // arguments (unspecified in C++): the same base from a seed everywhere.
      const double y = random_.uniform(0.0, box_.length_y);
      const double x = random_.uniform(0.0, box_.length_x);
      const Vec3 r(x, y, 0.0);
      try_at(r);
    }
    for (std::size_t k : shuffled_lattice()) {
      if (done()) break;
      try_at(lattice_point(k));
    }
  }

  // Holes: points farther than the cover distance from every centre get a
  // sphere, lowered so that it touches but does not overlap its neighbours.
  // Only for spheres of the pile's size: lowered spheres of another size
  // stack and open gaps a pile sphere can pass through sideways.
  void fill_holes() {
    for (std::size_t k : shuffled_lattice()) {
      Vec3 r = lattice_point(k);
      const double d = next_;
      bool covered = false;
      double z = 0.0;
      grid_.for_near(r, [&](std::size_t q) {
        const double contact = 0.5 * (d + diameter_[q]);
        const double rho2 = in_plane(box_, r, centre_[q]).squaredNorm();
        if (rho2 < std::pow(kMonolayerCoverDistance * contact, 2)) covered = true;
        if (rho2 < contact * contact) z = std::min(z, centre_[q].z() - std::sqrt(contact * contact - rho2));
      });
      if (covered) continue;
      r.z() = z;
      accept(r, d);
    }
  }

  void append_to(Particles& particles) const {
    auto next_id = static_cast<std::int32_t>(particles.size());
    for (std::size_t k = 0; k < centre_.size(); ++k)
      particles.add(centre_[k], Vec3::Zero(), Vec3::Zero(), diameter_[k], sphere_mass(diameter_[k]), true,
                    next_id++);
  }

 private:
  double draw() { return scale_ * draw_diameter(random_, polydispersity_); }

  void accept(const Vec3& r, double d) {
    grid_.insert(centre_.size(), r);
    centre_.push_back(r);
    diameter_.push_back(d);
    covered_area_ += 0.25 * 3.14159265358979323846 * d * d;
    next_ = draw();
  }

  void try_at(const Vec3& r) {
    bool ok = true;
    grid_.for_near(r, [&](std::size_t k) {
      const double reach = 0.5 * (next_ + diameter_[k]);
      if (in_plane(box_, r, centre_[k]).squaredNorm() < reach * reach) ok = false;
    });
    if (ok) accept(r, next_);
  }

  // The candidate lattice, spacing 0.05 d, in an order drawn once per layer
  // (Fisher-Yates with our own generator); both passes use the same order.
  const std::vector<std::size_t>& shuffled_lattice() {
    if (lattice_.empty()) {
      gx_ = static_cast<std::size_t>(std::ceil(box_.length_x / kLatticeSpacing));
      gy_ = static_cast<std::size_t>(std::ceil(box_.length_y / kLatticeSpacing));
      lattice_.resize(gx_ * gy_);
      for (std::size_t k = 0; k < lattice_.size(); ++k) lattice_[k] = k;
      for (std::size_t k = lattice_.size(); k > 1; --k)
        std::swap(lattice_[k - 1], lattice_[static_cast<std::size_t>(random_.next_u64() % k)]);
    }
    return lattice_;
  }
  Vec3 lattice_point(std::size_t k) const { return cell_centre(box_, gx_, gy_, k % gx_, k / gx_, 0.0); }

  static constexpr double kLatticeSpacing = 0.05;
  PeriodicBox box_;
  double polydispersity_, scale_;
  Random& random_;
  PlaneGrid grid_;
  std::vector<Vec3> centre_;
  std::vector<double> diameter_;
  double covered_area_ = 0.0;
  double next_;  // the diameter of the next sphere to place
  std::vector<std::size_t> lattice_;
  std::size_t gx_ = 0, gy_ = 0;
};

}  // namespace

void add_monolayer_base(Particles& particles, const PeriodicBox& box, double polydispersity, Random& random) {
  GluedLayer layer(box, polydispersity, 1.0, random);
  layer.add_without_overlap(0.0);
  layer.fill_holes();
  layer.append_to(particles);
}

double add_sparse_base(Particles& particles, const PeriodicBox& box, double polydispersity, double diameter,
                       double area_fraction, Random& random) {
  GluedLayer layer(box, polydispersity, diameter, random);
  layer.add_without_overlap(area_fraction);
  if (area_fraction > 0.0 && layer.covered_fraction() < area_fraction)
    throw InputError("base_area_fraction", "a random layer without overlaps covers at most " +
                                               format_number(layer.covered_fraction()) + " here, asked for " +
                                               format_number(area_fraction));
  // The plate: touching spheres on a square lattice, their tops at the
  // glued spheres' bottoms (z = -lambda/2 for the mean diameter).
  const auto nx = static_cast<std::size_t>(std::ceil(box.length_x / kPlateSphereDiameter));
  const auto ny = static_cast<std::size_t>(std::ceil(box.length_y / kPlateSphereDiameter));
  const double z = -0.5 * diameter - 0.5 * kPlateSphereDiameter;
  auto next_id = static_cast<std::int32_t>(particles.size());
  for (std::size_t iy = 0; iy < ny; ++iy)
    for (std::size_t ix = 0; ix < nx; ++ix)
      particles.add(cell_centre(box, nx, ny, ix, iy, z), Vec3::Zero(), Vec3::Zero(), kPlateSphereDiameter,
                    sphere_mass(kPlateSphereDiameter), true, next_id++);
  layer.append_to(particles);
  return layer.covered_fraction();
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
    if (rk.z() + half_k < kPlateTop) continue;  // a sparse base's plate, under its holes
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
