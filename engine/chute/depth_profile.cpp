#include "chute/depth_profile.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "chute/errors.hpp"
#include "chute/pile_summary.hpp"

namespace chute {

namespace {
constexpr double kPi = std::numbers::pi;
constexpr int kSecondXX = 0, kSecondYY = 1, kSecondZZ = 2, kSecondXY = 3, kSecondXZ = 4, kSecondYZ = 5;
}  // namespace

double sphere_volume_between(double z0, double radius, double lo, double hi) {
  auto below = [&](double z) {  // volume of the sphere under the plane at z
    const double h = std::clamp(z - (z0 - radius), 0.0, 2.0 * radius);
    return kPi * h * h * (3.0 * radius - h) / 3.0;
  };
  return below(hi) - below(lo);
}

namespace {

// The bins of a frame spanning `span` d (up to `height`), refused with an
// InputError naming `field` beyond kMaxProfileBins.
std::size_t frame_bins(double span, double height, double bin_width, const char* field) {
  const double bins = std::ceil(span / bin_width);
  if (!(bins <= static_cast<double>(kMaxProfileBins)))
    throw InputError(field, "a frame of " + format_number(bins) + " bins (height " + format_number(height) +
                                " d / bin_width " + format_number(bin_width) + " d) is beyond the " +
                                std::to_string(kMaxProfileBins) + " bins a frame may have");
  return static_cast<std::size_t>(bins);
}

}  // namespace

void validate(const ProfileSpec& spec) {
  if (!(spec.bin_width >= 1e-3 && spec.bin_width <= 10.0))
    throw InputError("bin_width", "must be in [0.001, 10] d, got " + format_number(spec.bin_width));
  if (!(spec.every > 0)) throw InputError("every", "sampling interval must be > 0 steps");
  if (!(spec.window >= spec.every) || spec.window % spec.every != 0)
    throw InputError("window", "must be a positive multiple of the sampling interval " +
                                   std::to_string(spec.every) + ", got " + std::to_string(spec.window));
  if (!(spec.height >= 0.0 && spec.height <= 1e5))
    throw InputError("height", "must be in [0, 1e5] d, got " + format_number(spec.height));
  // A given height fixes the frame's size before any pile exists: refuse it
  // here, before a run is built (the profiler checks the height it derives).
  if (spec.height > 0.0) frame_bins(spec.height, spec.height, spec.bin_width, "height");
}

DepthProfiler::DepthProfiler(const ProfileSpec& spec, double pile_height, double area) : spec_(spec) {
  validate(spec);
  const double height = spec.height > 0.0 ? spec.height : 1.5 * pile_height + 5.0;
  bins_ = frame_bins(height - z_low_, height, spec.bin_width, spec.height > 0.0 ? "height" : "bin_width");
  area_ = area;
  reset();
}

DepthProfiler::DepthProfiler(const ProfileSpec& spec, const Simulation& sim)
    : DepthProfiler(spec, spec.height > 0.0 ? 0.0 : summarize(sim).height, sim.box().area()) {}

void DepthProfiler::reset() {
  for (std::vector<double>* v : {&volume_, &count_, &mass_}) v->assign(bins_, 0.0);
  for (auto& v : momentum_) v.assign(bins_, 0.0);
  for (auto& v : spin_) v.assign(bins_, 0.0);
  for (auto& v : second_) v.assign(bins_, 0.0);
  for (auto& v : contact_) v.assign(bins_, 0.0);
  samples_ = 0;
}

void DepthProfiler::sample(const Simulation& sim) {
  begin_sample(sim.step_count(), sim.time());
  // Sums in id order: the same bits whatever the storage order. Read in
  // place (a run samples often), as a PileSample holds them: the touching
  // pairs in the order of their ids.
  const Particles& p = sim.particles();
  const std::vector<std::size_t> index_by_id = p.index_by_id();
  add_particles(p, index_by_id, sim.base_surface());
  const NeighbourList& list = sim.neighbour_list();
  const double origin = sim.base_surface() + z_low_;
  list.for_each_pair_by_ids(index_by_id, [&](std::size_t k) {
    if (!(list.result[k].overlap > 0.0)) return;  // apart: no force
    const Vec3& r_i = p.position[list.first[k]];
    add_contact(r_i, sim.box().separation(r_i, p.position[list.second[k]]), list.result[k].force_on_first,
                origin);
  });
  ++samples_;
}

void DepthProfiler::sample(const PileSample& pile) {
  begin_sample(pile.step, pile.time);
  const Particles& p = pile.particles;
  add_particles(p, pile.index_by_id, pile.base_surface);
  const double origin = pile.base_surface + z_low_;
  for (const TouchingPair& pair : pile.contacts) {
    const Vec3& r_i = p.position[pair.first];
    add_contact(r_i, pile.box.separation(r_i, p.position[pair.second]), pair.force_on_first, origin);
  }
  ++samples_;
}

void DepthProfiler::begin_sample(std::int64_t step, double time) {
  if (samples_ == 0) {
    start_step_ = step;
    start_time_ = time;
  }
  last_step_ = step;
  last_time_ = time;
}

void DepthProfiler::add_particles(const Particles& p, const std::vector<std::size_t>& index_by_id,
                                  double base) {
  const double w = spec_.bin_width;
  const auto last_bin = static_cast<double>(bins_ - 1);
  for (std::size_t i : index_by_id) {
    if (p.is_fixed(i)) continue;
    const double z = p.position[i].z() - base - z_low_;  // from the bottom of bin 0
    const double radius = 0.5 * p.diameter[i];
    const double first = std::clamp(std::floor((z - radius) / w), 0.0, last_bin);
    const double last = std::clamp(std::floor((z + radius) / w), 0.0, last_bin);
    const double sphere_volume = kPi / 6.0 * p.diameter[i] * p.diameter[i] * p.diameter[i];
    const Vec3& v = p.velocity[i];
    const Vec3& omega = p.angular_velocity[i];
    for (auto b = static_cast<std::size_t>(first); b <= static_cast<std::size_t>(last); ++b) {
      const double lo = static_cast<double>(b) * w;
      const double inside = sphere_volume_between(z, radius, lo, lo + w);
      if (inside <= 0.0) continue;
      const double fraction = inside / sphere_volume;
      const double m = p.mass[i] * fraction;
      volume_[b] += inside;
      count_[b] += fraction;
      mass_[b] += m;
      for (int a = 0; a < 3; ++a) {
        momentum_[a][b] += m * v[a];
        spin_[a][b] += m * omega[a];
      }
      second_[kSecondXX][b] += m * v.x() * v.x();
      second_[kSecondYY][b] += m * v.y() * v.y();
      second_[kSecondZZ][b] += m * v.z() * v.z();
      second_[kSecondXY][b] += m * v.x() * v.y();
      second_[kSecondXZ][b] += m * v.x() * v.z();
      second_[kSecondYZ][b] += m * v.y() * v.z();
    }
  }
}

void DepthProfiler::add_contact(const Vec3& r_i, const Vec3& r_ij, const Vec3& f, double origin) {
  const double w = spec_.bin_width;
  const double top = static_cast<double>(bins_) * w;
  const double component[kStressComponents] = {f.x() * r_ij.x(), f.y() * r_ij.y(), f.z() * r_ij.z(),
                                               f.x() * r_ij.y(), f.x() * r_ij.z(), f.y() * r_ij.z()};
  // The branch vector's z extent, from the bottom of bin 0.
  const double z_i = r_i.z() - origin;
  const double lo = std::min(z_i, z_i - r_ij.z()), hi = std::max(z_i, z_i - r_ij.z());
  auto add = [&](std::size_t b, double share) {
    for (int c = 0; c < kStressComponents; ++c) contact_[c][b] += share * component[c];
  };
  if (hi - lo <= 0.0) {  // a horizontal branch: all of it in one bin
    if (lo >= 0.0 && lo < top) add(static_cast<std::size_t>(lo / w), 1.0);
    return;
  }
  const double from = std::max(lo, 0.0), to = std::min(hi, top);
  for (double b = std::floor(from / w); b * w < to; b += 1.0) {
    const double inside = std::min(to, (b + 1.0) * w) - std::max(from, b * w);
    if (inside > 0.0) add(static_cast<std::size_t>(b), inside / (hi - lo));
  }
}

ProfileFrame DepthProfiler::take_frame() {
  ProfileFrame f;
  f.start_step = start_step_;
  f.end_step = last_step_;
  f.start_time = start_time_;
  f.end_time = last_time_;
  f.samples = samples_;
  const double n = samples_ > 0 ? static_cast<double>(samples_) : 1.0;
  const double slab_volume = area_ * spec_.bin_width;
  auto resize = [&](std::vector<double>& v) { v.assign(bins_, 0.0); };
  for (std::vector<double>* v : {&f.z, &f.particle_count, &f.volume_fraction, &f.velocity_x, &f.velocity_y,
                                 &f.velocity_z, &f.spin_x, &f.spin_y, &f.spin_z, &f.temperature_x,
                                 &f.temperature_y, &f.temperature_z, &f.temperature, &f.strain_rate})
    resize(*v);
  for (int c = 0; c < kStressComponents; ++c) {
    resize(f.stress_kinetic[c]);
    resize(f.stress_contact[c]);
  }
  const int second_of[kStressComponents] = {kSecondXX, kSecondYY, kSecondZZ, kSecondXY, kSecondXZ, kSecondYZ};
  const int first_axis[kStressComponents] = {0, 1, 2, 0, 0, 1};
  const int second_axis[kStressComponents] = {0, 1, 2, 1, 2, 2};
  for (std::size_t b = 0; b < bins_; ++b) {
    f.z[b] = z_low_ + (static_cast<double>(b) + 0.5) * spec_.bin_width;
    f.particle_count[b] = count_[b] / n;
    f.volume_fraction[b] = volume_[b] / (n * slab_volume);
    for (int c = 0; c < kStressComponents; ++c) f.stress_contact[c][b] = contact_[c][b] / (n * slab_volume);
    if (mass_[b] <= 0.0) continue;  // empty bin: means and temperatures stay 0
    const double m = mass_[b];
    double mean[3];
    for (int a = 0; a < 3; ++a) mean[a] = momentum_[a][b] / m;
    f.velocity_x[b] = mean[0];
    f.velocity_y[b] = mean[1];
    f.velocity_z[b] = mean[2];
    f.spin_x[b] = spin_[0][b] / m;
    f.spin_y[b] = spin_[1][b] / m;
    f.spin_z[b] = spin_[2][b] / m;
    for (int c = 0; c < kStressComponents; ++c) {
      // sum m (v_a - <v_a>)(v_c - <v_c>) = sum m v_a v_c - M <v_a><v_c>
      const double fluctuation = second_[second_of[c]][b] - m * mean[first_axis[c]] * mean[second_axis[c]];
      f.stress_kinetic[c][b] = fluctuation / (n * slab_volume);
    }
    f.temperature_x[b] = std::max(0.0, second_[kSecondXX][b] / m - mean[0] * mean[0]);
    f.temperature_y[b] = std::max(0.0, second_[kSecondYY][b] / m - mean[1] * mean[1]);
    f.temperature_z[b] = std::max(0.0, second_[kSecondZZ][b] / m - mean[2] * mean[2]);
    f.temperature[b] = f.temperature_x[b] + f.temperature_y[b] + f.temperature_z[b];
  }
  for (std::size_t b = 0; b < bins_; ++b) {
    const std::size_t lo = b > 0 ? b - 1 : b, hi = b + 1 < bins_ ? b + 1 : b;
    if (hi > lo) f.strain_rate[b] = (f.velocity_x[hi] - f.velocity_x[lo]) / (f.z[hi] - f.z[lo]);
  }
  reset();
  return f;
}

}  // namespace chute
