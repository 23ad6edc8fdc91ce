#include "chute/list_validity.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace chute {

namespace {
constexpr double kInfinity = std::numeric_limits<double>::infinity();
}  // namespace

void ListValidity::reset(const Particles& particles, const PeriodicBox& box, double contact_reach) {
  double z_low = kInfinity, z_high = -kInfinity;
  for (const Vec3& r : particles.position) {
    z_low = std::min(z_low, r.z());
    z_high = std::max(z_high, r.z());
  }
  reset(particles, box, contact_reach, z_low, z_high);
}

void ListValidity::reset(const Particles& particles, const PeriodicBox& box, double contact_reach,
                         double z_low, double z_high) {
  const std::size_t n = particles.size();
  length_x_ = box.length_x;
  length_y_ = box.length_y;
  contact_reach_ = contact_reach;
  reference_.resize(n);
  layer_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3& r = particles.position[i];
    reference_[i] = Vec3(r.x() + static_cast<double>(particles.image_x[i]) * length_x_,
                         r.y() + static_cast<double>(particles.image_y[i]) * length_y_, r.z());
  }
  // Layers a quarter of the reach thick: a run of them close enough to meet
  // is then at most a quarter of the reach taller than it must be. A pile
  // spread over an extreme height gets thicker layers, never too many.
  const double extent = z_high >= z_low ? z_high - z_low : 0.0;
  width_ = std::max(0.25 * contact_reach, extent / static_cast<double>(kMaxLayers - 1));
  layers_ = static_cast<std::size_t>(extent / width_) + 1;
  for (std::size_t i = 0; i < n; ++i)
    layer_[i] = std::min(static_cast<std::uint32_t>((particles.position[i].z() - z_low) / width_),
                         static_cast<std::uint32_t>(layers_ - 1));
  empty_.assign(kSlots * layers_, 0.0);
  for (std::size_t l = 0; l < layers_; ++l)
    for (std::size_t a = 0; a < 3; ++a) {
      empty_[kSlots * l + a] = kInfinity;
      empty_[kSlots * l + 3 + a] = -kInfinity;
    }
  // A fixed sphere's displacement is zero for good: its layer's box holds 0.
  for (std::size_t i = 0; i < particles.fixed_count; ++i)
    for (std::size_t a = 0; a < 3; ++a) {
      double* b = &empty_[kSlots * layer_[i]];
      b[a] = std::min(b[a], 0.0);
      b[3 + a] = std::max(b[3 + a], 0.0);
    }
  boxes_.assign(1, empty_);
}

void ListValidity::prepare(int threads) { boxes_.resize(static_cast<std::size_t>(std::max(threads, 1))); }

void ListValidity::start(int t) { boxes_[static_cast<std::size_t>(t)] = empty_; }

void ListValidity::finish(int threads) {
  std::vector<double>& into = boxes_[0];
  const std::size_t parts = std::min(boxes_.size(), static_cast<std::size_t>(std::max(threads, 1)));
  for (std::size_t t = 1; t < parts; ++t) {
    const std::vector<double>& part = boxes_[t];
    for (std::size_t l = 0; l < layers_; ++l)
      for (std::size_t a = 0; a < 3; ++a) {
        into[kSlots * l + a] = std::min(into[kSlots * l + a], part[kSlots * l + a]);
        into[kSlots * l + 3 + a] = std::max(into[kSlots * l + 3 + a], part[kSlots * l + 3 + a]);
      }
  }
}

double ListValidity::relative_displacement_bound() const {
  const std::vector<double>& b = boxes_[0];
  // Two particles touching now are less than the reach apart in height, so
  // at the build they were less than reach + 2 max|dz| apart: within `span`
  // layers of each other.
  double dz_max = 0.0;
  for (std::size_t l = 0; l < layers_; ++l)
    if (b[kSlots * l + 2] <= b[kSlots * l + 5])  // a layer with particles
      dz_max = std::max({dz_max, -b[kSlots * l + 2], b[kSlots * l + 5]});
  const double span_layers = std::ceil((contact_reach_ + 2.0 * dz_max) / width_);
  const std::size_t span =
      span_layers < static_cast<double>(layers_) ? static_cast<std::size_t>(span_layers) : layers_;
  // The box of each run of span + 1 layers bounds |d_i - d_j| for any two
  // of its particles.
  double largest2 = 0.0;
  for (std::size_t first = 0; first < layers_; ++first) {
    double low[3] = {kInfinity, kInfinity, kInfinity}, high[3] = {-kInfinity, -kInfinity, -kInfinity};
    const std::size_t last = std::min(layers_ - 1, first + span);
    for (std::size_t l = first; l <= last; ++l)
      for (std::size_t a = 0; a < 3; ++a) {
        low[a] = std::min(low[a], b[kSlots * l + a]);
        high[a] = std::max(high[a], b[kSlots * l + 3 + a]);
      }
    if (!(low[0] <= high[0])) continue;  // no particles in the run
    double extent2 = 0.0;
    for (std::size_t a = 0; a < 3; ++a) extent2 += (high[a] - low[a]) * (high[a] - low[a]);
    largest2 = std::max(largest2, extent2);
    if (last == layers_ - 1) break;  // later runs are parts of this one
  }
  return std::sqrt(largest2);
}

std::size_t ListValidity::memory_bytes() const {
  std::size_t box_bytes = empty_.capacity() * sizeof(double);
  for (const std::vector<double>& b : boxes_) box_bytes += b.capacity() * sizeof(double);
  return reference_.capacity() * sizeof(Vec3) + layer_.capacity() * sizeof(std::uint32_t) + box_bytes;
}

}  // namespace chute
