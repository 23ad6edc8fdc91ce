#include "chute/pile_measures.hpp"

#include <algorithm>
#include <cmath>

namespace chute {

namespace {

// Highest z where phi crosses `level` going down from the top.
double crossing_height(const ProfileFrame& f, double level) {
  for (std::size_t b = f.bins(); b-- > 1;) {
    if (f.volume_fraction[b - 1] >= level && f.volume_fraction[b] < level) {
      const double lo = f.volume_fraction[b - 1], hi = f.volume_fraction[b];
      return f.z[b - 1] + (lo - level) / (lo - hi) * (f.z[b] - f.z[b - 1]);
    }
  }
  return 0.0;
}

double mean_between(const ProfileFrame& f, const std::vector<double>& field, double lo, double hi) {
  double sum = 0.0;
  int count = 0;
  for (std::size_t b = 0; b < f.bins(); ++b) {
    if (f.z[b] < lo || f.z[b] > hi) continue;
    sum += field[b];
    ++count;
  }
  return count > 0 ? sum / count : 0.0;
}

}  // namespace

PileMeasures measure_pile(const ProfileFrame& f, double particle_volume, double area, double gravity) {
  PileMeasures m;
  if (f.bins() < 2) return m;
  const double phi_max = *std::max_element(f.volume_fraction.begin(), f.volume_fraction.end());
  const double first_height = crossing_height(f, 0.5 * phi_max);
  m.bulk_volume_fraction = mean_between(f, f.volume_fraction, 0.25 * first_height, 0.75 * first_height);
  if (m.bulk_volume_fraction <= 0.0) return m;
  m.height = crossing_height(f, 0.5 * m.bulk_volume_fraction);
  m.height_from_count = particle_volume / (area * m.bulk_volume_fraction);
  m.surface_velocity = mean_between(f, f.velocity_x, m.height - 1.0, m.height);
  double mass = 0.0, momentum = 0.0;
  for (std::size_t b = 0; b < f.bins(); ++b) {
    mass += f.volume_fraction[b];
    momentum += f.volume_fraction[b] * f.velocity_x[b];
  }
  m.depth_averaged_velocity = mass > 0.0 ? momentum / mass : 0.0;
  if (m.height > 0.0 && gravity > 0.0) m.froude_number = m.surface_velocity / std::sqrt(gravity * m.height);
  return m;
}

}  // namespace chute
