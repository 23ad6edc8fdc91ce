#include "chute/cell_grid.hpp"

#include <algorithm>
#include <cmath>

#include "chute/errors.hpp"

namespace chute {

namespace {
// A pile may throw a few particles high, but a grid this tall means the
// integration has gone wrong; refusing it keeps memory bounded.
constexpr std::size_t kMaxCellsZ = 1u << 20;
}  // namespace

void CellGrid::check_box(const PeriodicBox& box, double min_cell_size) {
  if (!(box.length_x >= 3.0 * min_cell_size))
    throw InputError("length_x", "box length " + format_number(box.length_x) +
                                     " is below 3 neighbour cells of " + format_number(min_cell_size));
  if (!(box.length_y >= 3.0 * min_cell_size))
    throw InputError("length_y", "box length " + format_number(box.length_y) +
                                     " is below 3 neighbour cells of " + format_number(min_cell_size));
  // The base holds one to three fixed spheres per d^2: a box beyond these
  // would be refused only after minutes of building, or not at all.
  if (!(box.length_x <= kMaxBoxLength))
    throw InputError("length_x", "box length must be at most " + format_number(kMaxBoxLength) + " d, got " +
                                     format_number(box.length_x));
  if (!(box.length_y <= kMaxBoxLength))
    throw InputError("length_y", "box length must be at most " + format_number(kMaxBoxLength) + " d, got " +
                                     format_number(box.length_y));
  if (!(box.area() <= kMaxBaseArea))
    throw InputError("length_x", "the base area L_x L_y must be at most " + format_number(kMaxBaseArea) +
                                     " d^2, got " + format_number(box.area()));
}

void CellGrid::bin(const Particles& particles, const PeriodicBox& box, double min_cell_size) {
  check_box(box, min_cell_size);
  const std::size_t n = particles.size();
  nx_ = static_cast<std::size_t>(box.length_x / min_cell_size);
  ny_ = static_cast<std::size_t>(box.length_y / min_cell_size);
  double z_lo = 0.0, z_hi = 0.0;
  if (n > 0) {
    z_lo = z_hi = particles.position[0].z();
    for (const Vec3& r : particles.position) {
      z_lo = std::min(z_lo, r.z());
      z_hi = std::max(z_hi, r.z());
    }
  }
  const double z_cells = std::floor((z_hi - z_lo) / min_cell_size) + 1.0;
  if (!(z_cells <= static_cast<double>(kMaxCellsZ)))
    throw InputError(
        "position", "particles span " + format_number(z_hi - z_lo) + " in z, more than the cell grid allows");
  nz_ = static_cast<std::size_t>(z_cells);
  z_min_ = z_lo;
  inv_wx_ = static_cast<double>(nx_) / box.length_x;
  inv_wy_ = static_cast<double>(ny_) / box.length_y;
  inv_wz_ = 1.0 / min_cell_size;

  const std::size_t cells = nx_ * ny_ * nz_;
  particle_cell_.resize(n);
  cell_start_.assign(cells + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3& r = particles.position[i];
    const std::size_t cx = std::min(nx_ - 1, static_cast<std::size_t>(r.x() * inv_wx_));
    const std::size_t cy = std::min(ny_ - 1, static_cast<std::size_t>(r.y() * inv_wy_));
    const std::size_t cz = std::min(nz_ - 1, static_cast<std::size_t>((r.z() - z_min_) * inv_wz_));
    const std::size_t c = (cz * ny_ + cy) * nx_ + cx;
    particle_cell_[i] = c;
    ++cell_start_[c + 1];
  }
  for (std::size_t c = 0; c < cells; ++c) cell_start_[c + 1] += cell_start_[c];
  sorted_.resize(n);
  std::vector<std::size_t> fill(cell_start_.begin(), cell_start_.end() - 1);
  for (std::size_t i = 0; i < n; ++i) sorted_[fill[particle_cell_[i]]++] = static_cast<std::uint32_t>(i);
}

std::size_t CellGrid::forward_neighbour_cells(std::size_t cell, std::size_t out[13]) const {
  const std::size_t cx = cell % nx_;
  const std::size_t cy = (cell / nx_) % ny_;
  const std::size_t cz = cell / (nx_ * ny_);
  std::size_t count = 0;
  for (int dz = 0; dz <= 1; ++dz) {
    if (dz > 0 && cz + 1 == nz_) continue;
    const std::size_t z = cz + static_cast<std::size_t>(dz);
    for (int dy = dz == 0 ? 0 : -1; dy <= 1; ++dy) {
      const std::size_t y = (cy + ny_ + static_cast<std::size_t>(dy + 1) - 1) % ny_;
      for (int dx = dz == 0 && dy == 0 ? 1 : -1; dx <= 1; ++dx) {
        const std::size_t x = (cx + nx_ + static_cast<std::size_t>(dx + 1) - 1) % nx_;
        out[count++] = (z * ny_ + y) * nx_ + x;
      }
    }
  }
  return count;
}

}  // namespace chute
