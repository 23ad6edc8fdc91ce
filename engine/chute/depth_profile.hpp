#pragma once
// Time-binned depth profiles: bins in z measured from the base's surface,
// each frame the average of samples taken every S steps over a window of W
// steps.
//
// Every particle quantity is shared among the bins by the exact volume of
// the sphere inside each slab (not by where its centre lies), so phi is the
// true volume fraction and integrals over z do not depend on the bin width:
//   phi_b      = sum_i V_ib / (A w)                   (mobile particles only)
//   v_b        = sum m_i f_ib v_i / sum m_i f_ib      (f_ib = V_ib / V_i; likewise the spin)
//   T_a,b      = <v_a^2>_b - <v_a>_b^2  over the window (the paper's T = T_x + T_y + T_z)
//   sigma_b    = kinetic + contact, compression positive (sigma_zz is the
//                weight of what lies above):
//     kinetic  = sum m_i f_ib (v_i - v_b)_a (v_i - v_b)_c / (A w)
//     contact  = sum_contacts (F_ij)_a (r_ij)_c s_cb / (A w), F_ij the force on i,
//                r_ij = r_i - r_j, s_cb the fraction of the branch vector's z extent
//                inside bin b (contacts with the base included: they carry the weight).
//   So sigma_xz is the x force per area across horizontal planes, which for
//   flow along +x is negative: -sigma_xz / sigma_zz = tan(theta) in steady
//   flow, the paper's stress ratio (stress_ratio()).
// The strain rate dv_x/dz is the central difference of the frame's v_x.
#include <cstdint>
#include <vector>

#include "chute/pile_sample.hpp"
#include "chute/simulation.hpp"

namespace chute {

struct ProfileSpec {
  double bin_width = 0.5;  // [d]
  double height = 0.0;     // bins cover [-1 d, height) above the base surface; 0: pile height x 1.5 + 5 d
  std::int64_t window = 10000;  // W, steps per frame
  std::int64_t every = 100;     // S, steps between samples
};

// Stress components in the order they are stored.
enum StressComponent { kXX, kYY, kZZ, kXY, kXZ, kYZ, kStressComponents };

struct ProfileFrame {
  std::int64_t start_step = 0, end_step = 0;
  double start_time = 0.0, end_time = 0.0;
  int samples = 0;
  std::vector<double> z;  // bin centres above the base surface
  std::vector<double> particle_count, volume_fraction;
  std::vector<double> velocity_x, velocity_y, velocity_z;
  std::vector<double> spin_x, spin_y, spin_z;
  std::vector<double> temperature_x, temperature_y, temperature_z, temperature;
  std::vector<double> strain_rate;  // dv_x/dz
  std::vector<double> stress_kinetic[kStressComponents];
  std::vector<double> stress_contact[kStressComponents];
  double stress(StressComponent c, std::size_t bin) const {
    return stress_kinetic[c][bin] + stress_contact[c][bin];
  }
  // -sigma_xz / sigma_zz, the effective friction tan(theta) of a steady flow.
  double stress_ratio(std::size_t bin) const { return -stress(kXZ, bin) / stress(kZZ, bin); }
  std::size_t bins() const { return z.size(); }
};

// Accumulates samples into frames. Usage: call `sample(sim)` (or sample a
// PileSample) after every step for which `due(step)` is true;
// `frame_ready()` turns true when the window is complete, and
// `take_frame()` returns it and starts the next.
class DepthProfiler {
 public:
  // Validates the spec (InputError naming the field) and fixes the bins:
  // for a spec without a height, from the pile's height (PileSummary::height)
  // at the start; `area` is the box's.
  DepthProfiler(const ProfileSpec& spec, double pile_height, double area);
  DepthProfiler(const ProfileSpec& spec, const Simulation& sim);

  bool due(std::int64_t step) const { return step % spec_.every == 0; }
  // The same bits from either, for the same pile.
  void sample(const Simulation& sim);
  void sample(const PileSample& pile);
  bool frame_ready() const { return samples_ >= spec_.window / spec_.every; }
  ProfileFrame take_frame();

  std::size_t bins() const { return bins_; }
  double bin_bottom(std::size_t b) const { return z_low_ + static_cast<double>(b) * spec_.bin_width; }

 private:
  void reset();
  void begin_sample(std::int64_t step, double time);
  // The mobile particles, in the order of `index_by_id` (their ids).
  void add_particles(const Particles& p, const std::vector<std::size_t>& index_by_id, double base);
  // One touching pair's contact stress: r_i the first particle's position,
  // r_ij = r_i - r_j, f the force on it; `origin` the bottom of bin 0.
  // Called for the pairs in the order of their ids.
  void add_contact(const Vec3& r_i, const Vec3& r_ij, const Vec3& f, double origin);

  ProfileSpec spec_;
  std::size_t bins_ = 0;
  double z_low_ = -1.0;  // relative to the base surface
  double area_ = 0.0;
  // Sums over the window's samples, per bin.
  std::vector<double> volume_, count_, mass_;
  std::vector<double> momentum_[3], spin_[3], second_[6];  // second: xx yy zz xy xz yz of m v v
  std::vector<double> contact_[kStressComponents];
  int samples_ = 0;
  std::int64_t start_step_ = 0, last_step_ = 0;
  double start_time_ = 0.0, last_time_ = 0.0;
};

// Refuses a bad spec with an InputError naming the field.
void validate(const ProfileSpec& spec);

// The most bins a frame may have: each bin's ~30 values travel in every
// frame and are kept by every subscriber.
inline constexpr std::size_t kMaxProfileBins = 100000;

// Exact volume of a sphere (centre z0, radius R) between the planes lo and hi.
double sphere_volume_between(double z0, double radius, double lo, double hi);

}  // namespace chute
