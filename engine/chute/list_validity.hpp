#pragma once
// When the neighbour list must be rebuilt: a pair left out of the list was
// farther apart than contact by at least the skin at the build, so the list
// stays valid as long as no two particles that may meet have moved by the
// skin relative to each other.
//
// The usual rule bounds each particle's own travel (rebuild once twice the
// largest displacement reaches the skin). On a chute that pays for the mean
// flow, which carries neighbours along together at several d per tau and
// changes no distance. Here the particles are grouped by their height at
// the build into thin layers; each layer keeps the box that its particles'
// displacements since the build span, and the bound is the largest box of
// any run of consecutive layers close enough in height for their particles
// to meet. On a shear flow it grows with the shear across a diameter and
// with the fluctuations, not with the flow speed. It is never above the
// usual rule's bound (the boxes hold zero displacement, fixed spheres,
// only where fixed spheres are), and like every part of the step its answer
// does not depend on the threads (minima and maxima are exact in any order).
#include <cstddef>
#include <vector>

#include "chute/box.hpp"
#include "chute/particles.hpp"

namespace chute {

class ListValidity {
 public:
  // At a build: remembers the particles' positions (unwrapped) and puts
  // each in its layer. `contact_reach` bounds every pair's contact distance
  // (the largest diameter).
  void reset(const Particles& particles, const PeriodicBox& box, double contact_reach);
  // The same for a run shared among processes (engine/chute_mpi): the
  // layers span [z_low, z_high], the height range of every process's
  // particles, so that each process puts a height in the same layer.
  void reset(const Particles& particles, const PeriodicBox& box, double contact_reach, double z_low,
             double z_high);

  // Before the drift pass, on one thread: room for `threads` threads' boxes.
  void prepare(int threads);
  // Thread t starts its boxes for this step (empty, or zero where fixed spheres are).
  void start(int t);
  // Thread t takes particle i's displacement since the build into its layer's box.
  [[gnu::always_inline]] void note(int t, std::size_t i, const Vec3& position, std::int32_t image_x,
                                   std::int32_t image_y) {
    const Vec3& from = reference_[i];
    const double d[3] = {position.x() + static_cast<double>(image_x) * length_x_ - from.x(),
                         position.y() + static_cast<double>(image_y) * length_y_ - from.y(),
                         position.z() - from.z()};
    double* b = &boxes_[static_cast<std::size_t>(t)][kSlots * layer_[i]];
    for (int a = 0; a < 3; ++a) {
      b[a] = d[a] < b[a] ? d[a] : b[a];
      b[3 + a] = d[a] > b[3 + a] ? d[a] : b[3 + a];
    }
  }
  // After the pass, on one thread: joins the boxes of the `threads` that took part.
  void finish(int threads);
  // The boxes that finish joined: per layer the lowest x, y and z
  // displacement, then the highest. A shared run joins them with the other
  // processes' (minima of the lows, maxima of the highs) before asking for
  // the bound, which is then the bound of one process holding them all.
  std::vector<double>& joined_boxes() { return boxes_[0]; }
  // The bound on the relative displacement since the build of any two
  // particles that may touch now (after finish). The list is valid while it
  // stays below the skin; needs_rebuild keeps a margin far above rounding.
  double relative_displacement_bound() const;
  bool needs_rebuild(double skin) const { return relative_displacement_bound() >= (1.0 - 1e-6) * skin; }

  std::size_t memory_bytes() const;

 private:
  // Per layer: lowest x, y, z displacement, then highest.
  static constexpr std::size_t kSlots = 6;
  static constexpr std::size_t kMaxLayers = 4096;

  std::vector<Vec3> reference_;       // positions at the build, unwrapped (storage order)
  std::vector<std::uint32_t> layer_;  // layer of each particle (storage order)
  std::vector<double> empty_;         // the boxes a step starts from
  // One box set per thread; finish merges them into the first.
  std::vector<std::vector<double>> boxes_;
  std::size_t layers_ = 0;
  double width_ = 0.0;
  double contact_reach_ = 0.0;
  double length_x_ = 0.0;
  double length_y_ = 0.0;
};

}  // namespace chute
