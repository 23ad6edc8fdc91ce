#include "chute/pile_measures.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace chute {

double profile_height(const ProfileFrame& f, double bulk) {
  const double level = 0.5 * bulk;
  for (std::size_t b = f.bins(); b-- > 1;) {
    if (f.volume_fraction[b - 1] >= level && f.volume_fraction[b] < level) {
      const double lo = f.volume_fraction[b - 1], hi = f.volume_fraction[b];
      return f.z[b - 1] + (lo - level) / (lo - hi) * (f.z[b] - f.z[b - 1]);
    }
  }
  return 0.0;
}

double bulk_volume_fraction(const ProfileFrame& f, double height) {
  double sum = 0.0;
  int count = 0;
  for (std::size_t b = 0; b < f.bins(); ++b) {
    if (f.z[b] < kBulkLow * height || f.z[b] > kBulkHigh * height) continue;
    sum += f.volume_fraction[b];
    ++count;
  }
  return count > 0 ? sum / count : 0.0;
}

namespace {
// v_x weighted by phi over the bins with centres in [lo, hi]; empty bins
// carry no weight (and may hold no velocity). 0 if none holds particles.
double weighted_velocity(const ProfileFrame& f, double lo, double hi) {
  double mass = 0.0, momentum = 0.0;
  for (std::size_t b = 0; b < f.bins(); ++b) {
    if (f.z[b] < lo || f.z[b] > hi || !(f.volume_fraction[b] > 0.0)) continue;
    mass += f.volume_fraction[b];
    momentum += f.volume_fraction[b] * f.velocity_x[b];
  }
  return mass > 0.0 ? momentum / mass : 0.0;
}
}  // namespace

double surface_velocity(const ProfileFrame& f, double height) {
  return weighted_velocity(f, height - kSurfaceDepth, height);
}

double depth_averaged_velocity(const ProfileFrame& f) {
  return weighted_velocity(f, -std::numeric_limits<double>::infinity(),
                           std::numeric_limits<double>::infinity());
}

PileMeasures measure_pile(const ProfileFrame& f, double particle_volume, double area, double gravity) {
  PileMeasures m;
  if (f.bins() < 2) return m;
  const double phi_max = *std::max_element(f.volume_fraction.begin(), f.volume_fraction.end());
  m.bulk_volume_fraction = bulk_volume_fraction(f, profile_height(f, phi_max));
  if (m.bulk_volume_fraction <= 0.0) return m;
  m.height = profile_height(f, m.bulk_volume_fraction);
  m.height_from_count = particle_volume / (area * m.bulk_volume_fraction);
  m.surface_velocity = surface_velocity(f, m.height);
  m.depth_averaged_velocity = depth_averaged_velocity(f);
  if (m.height > 0.0 && gravity > 0.0) m.froude_number = m.surface_velocity / std::sqrt(gravity * m.height);
  return m;
}

}  // namespace chute
