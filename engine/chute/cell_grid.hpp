#pragma once
// A cell grid over the box: cells at least `min_cell_size` wide, periodic in
// x and y, spanning the particles' current extent in z. Particles are binned
// by a counting sort, so the order inside a cell is the storage order.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "chute/box.hpp"
#include "chute/particles.hpp"

namespace chute {

class CellGrid {
 public:
  // Throws InputError if the box holds fewer than 3 cells in x or y (the
  // 27-cell stencil would then visit a cell twice), or is larger than a
  // scene may be (kMaxBoxLength, kMaxBaseArea): scenes and restored states
  // both pass through here before anything is sized by the box.
  static void check_box(const PeriodicBox& box, double min_cell_size);

  void bin(const Particles& particles, const PeriodicBox& box, double min_cell_size);

  std::size_t cell_of(std::size_t particle) const { return particle_cell_[particle]; }
  std::size_t count_x() const { return nx_; }
  std::size_t count_y() const { return ny_; }
  std::size_t count_z() const { return nz_; }
  // Particles (storage indices) of one cell.
  const std::uint32_t* begin(std::size_t cell) const { return &sorted_[cell_start_[cell]]; }
  const std::uint32_t* end(std::size_t cell) const { return &sorted_[0] + cell_start_[cell + 1]; }
  // The forward half of the 27 cells around `cell`: the 13 cells whose
  // offset (dz, dy, dx) comes after (0, 0, 0) in lexicographic order,
  // clipped in z at the grid's ends. Over all cells, each two neighbouring
  // cells are visited once, from one of them (with at least 3 cells in x and
  // y, as check_box demands).
  std::size_t forward_neighbour_cells(std::size_t cell, std::size_t out[13]) const;
  // Storage indices sorted by cell, for spatial sorting.
  const std::vector<std::uint32_t>& particles_by_cell() const { return sorted_; }
  std::size_t memory_bytes() const {
    return particle_cell_.capacity() * sizeof(std::size_t) + cell_start_.capacity() * sizeof(std::size_t) +
           sorted_.capacity() * sizeof(std::uint32_t);
  }

 private:
  std::size_t nx_ = 0, ny_ = 0, nz_ = 0;
  double inv_wx_ = 0, inv_wy_ = 0, inv_wz_ = 0, z_min_ = 0;
  std::vector<std::size_t> particle_cell_;
  std::vector<std::size_t> cell_start_;
  std::vector<std::uint32_t> sorted_;
};

}  // namespace chute
