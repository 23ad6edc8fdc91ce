// Depth profiles against physics that must hold: the volume fraction
// integrates to the particles' volume, sigma_zz is the weight of what lies
// above (at rest and in flow), and the bin width leaves integrals unchanged.
#include <gtest/gtest.h>

#include <cmath>

#include "chute/depth_profile.hpp"
#include "chute/errors.hpp"
#include "chute/pile_summary.hpp"
#include "chute/scene.hpp"

namespace chute {
namespace {

constexpr double kPi = 3.14159265358979323846;

TEST(SphereVolume, SlicesAddUpAndMatchAMidpointIntegration) {
  EXPECT_NEAR(sphere_volume_between(0.3, 0.5, -10.0, 10.0), kPi / 6.0, 1e-15);
  EXPECT_NEAR(sphere_volume_between(0.3, 0.5, -10.0, 0.3), kPi / 12.0, 1e-15);
  const double lo = 0.1, hi = 0.55;  // against sum of pi (R^2 - z^2) dz
  double integral = 0.0;
  const int steps = 200000;
  for (int k = 0; k < steps; ++k) {
    const double z = lo + (k + 0.5) * (hi - lo) / steps - 0.3;
    if (std::abs(z) < 0.5) integral += kPi * (0.25 - z * z) * (hi - lo) / steps;
  }
  EXPECT_NEAR(sphere_volume_between(0.3, 0.5, lo, hi), integral, 1e-9);
}

// The weight per area of the mobile material above height z (relative to
// the base surface), from the particles themselves.
double weight_above(const Simulation& sim, double z) {
  const Particles& p = sim.particles();
  double weight = 0.0;
  for (std::size_t i = p.fixed_count; i < p.size(); ++i) {
    const double r = 0.5 * p.diameter[i];
    const double above = sphere_volume_between(p.position[i].z() - sim.base_surface(), r, z, 1e9);
    weight += p.mass[i] * above / (kPi / 6.0 * std::pow(p.diameter[i], 3));
  }
  return weight * -sim.gravity().z() / sim.box().area();
}

ProfileFrame measure(Simulation& sim, double bin_width, std::int64_t window, std::int64_t every) {
  DepthProfiler profiler(ProfileSpec{bin_width, 0.0, window, every}, sim);
  while (!profiler.frame_ready()) {
    sim.step();
    if (profiler.due(sim.step_count())) profiler.sample(sim);
  }
  return profiler.take_frame();
}

const Simulation& static_pile() {
  static const Simulation pile = [] {
    SceneSpec spec;
    spec.length_x = 10.0;
    spec.length_y = 10.0;
    spec.pile_count = 1500;
    spec.tilt_deg = 0.0;
    return build_scene(spec);
  }();
  return pile;
}

TEST(DepthProfile, VolumeFractionIntegratesToTheParticlesVolumeForAnyBinWidth) {
  for (double w : {0.2, 0.5, 1.3}) {
    Simulation sim = static_pile();
    const ProfileFrame f = measure(sim, w, 1, 1);
    double integral = 0.0, count = 0.0;
    for (std::size_t b = 0; b < f.bins(); ++b) {
      integral += f.volume_fraction[b] * w;
      count += f.particle_count[b];
    }
    const double expected = 1500.0 * kPi / 6.0 / sim.box().area();
    EXPECT_NEAR(integral, expected, 1e-12 * expected) << "bin width " << w;
    EXPECT_NEAR(count, 1500.0, 1e-9) << "bin width " << w;
  }
}

// sigma_zz in the bulk (2 d above the base, 3 d below the top) against the weight above.
void expect_weight_balance(const Simulation& sim, const ProfileFrame& f, double tolerance) {
  const double height = summarize(sim).height;
  int checked = 0;
  for (std::size_t b = 0; b < f.bins(); ++b) {
    if (f.z[b] < 2.0 || f.z[b] > height - 3.0) continue;
    const double weight = weight_above(sim, f.z[b]);
    EXPECT_NEAR(f.stress(kZZ, b), weight, tolerance * weight) << "z = " << f.z[b];
    ++checked;
  }
  EXPECT_GT(checked, 5);
}

TEST(DepthProfile, NormalStressIsTheWeightAboveInAStaticPile) {
  Simulation sim = static_pile();
  // A freshly settled pile still breathes: its slowest elastic mode (period
  // ~0.5 tau, damped over a few tau) swings the contact forces by ~5 %, so
  // the balance holds on the average over a few periods.
  const ProfileFrame f = measure(sim, 0.5, 30000, 100);
  expect_weight_balance(sim, f, 0.03);
}

// Tilted at once, the pile dilates as it starts to flow, and the vertical
// momentum of the material above a height changes: over half a tau that
// moves sigma_zz by up to 10 % from the weight. Over 2 tau it averages out
// (the pile rises by a fraction of d in all), and the balance must hold.
TEST(DepthProfile, NormalStressIsTheWeightAboveInAFlowingPile) {
  Simulation sim = static_pile();
  sim.set_tilt_deg(26.0);
  sim.run(20000);
  const ProfileFrame f = measure(sim, 0.5, 20000, 50);
  expect_weight_balance(sim, f, 0.05);
  EXPECT_GT(f.velocity_x[f.bins() / 3], 0.05) << "the pile must be flowing";
}

// The contact stress and the momentum are shared among bins in proportions
// that add up to one, so their integrals over z are the same for any bin
// width up to round-off. The kinetic stress is a second moment about each
// bin's own mean velocity: its integral moves by the variance of the mean
// velocity between sub-bins, tiny but not zero, hence the looser bound on
// the total.
TEST(DepthProfile, IntegratedStressAndMomentumDoNotDependOnTheBinWidth) {
  struct Integrals {
    double contact_zz, contact_xz, total_zz, total_xz, momentum;
  } reference{};
  for (double w : {0.25, 0.5, 1.0}) {
    Simulation sim = static_pile();
    sim.set_tilt_deg(26.0);
    sim.run(5000);
    const ProfileFrame f = measure(sim, w, 500, 50);
    Integrals in{};
    for (std::size_t b = 0; b < f.bins(); ++b) {
      in.contact_zz += f.stress_contact[kZZ][b] * w;
      in.contact_xz += f.stress_contact[kXZ][b] * w;
      in.total_zz += f.stress(kZZ, b) * w;
      in.total_xz += f.stress(kXZ, b) * w;
      in.momentum += f.volume_fraction[b] * f.velocity_x[b] * w;  // phi-weighted, as the mass weights
    }
    if (w == 0.25) {
      reference = in;
      EXPECT_GT(std::abs(reference.momentum), 1e-3) << "the pile must be moving";
      continue;
    }
    EXPECT_NEAR(in.contact_zz, reference.contact_zz, 1e-12 * std::abs(reference.contact_zz)) << w;
    EXPECT_NEAR(in.contact_xz, reference.contact_xz, 1e-12 * std::abs(reference.contact_xz)) << w;
    EXPECT_NEAR(in.momentum, reference.momentum, 1e-12 * std::abs(reference.momentum)) << w;
    EXPECT_NEAR(in.total_zz, reference.total_zz, 1e-6 * std::abs(reference.total_zz)) << w;
    EXPECT_NEAR(in.total_xz, reference.total_xz, 1e-6 * std::abs(reference.total_xz)) << w;
  }
}

TEST(DepthProfile, BadSpecsAreRefusedNamingTheField) {
  const Simulation& sim = static_pile();
  auto field_of = [&](ProfileSpec spec) {
    try {
      DepthProfiler profiler(spec, sim);
    } catch (const InputError& e) {
      return e.field();
    }
    return std::string("none");
  };
  EXPECT_EQ(field_of({0.0, 0.0, 100, 10}), "bin_width");
  EXPECT_EQ(field_of({0.5, 0.0, 100, 0}), "every");
  EXPECT_EQ(field_of({0.5, 0.0, 105, 10}), "window");
  EXPECT_EQ(field_of({0.5, -1.0, 100, 10}), "height");
  // Absurd but finite: a bin width that would make frames of no or of
  // countless bins, a height of 1e5 d with fine bins (gigabytes a frame).
  EXPECT_EQ(field_of({1e-300, 0.0, 100, 10}), "bin_width");
  EXPECT_EQ(field_of({1e-3, 1e5, 100, 10}), "height");
  EXPECT_EQ(field_of({0.5, 1e5, 100, 10}), "height");
  EXPECT_EQ(field_of({0.5, 0.9 * 0.5 * kMaxProfileBins, 100, 10}), "none");
  // A given height is refused by validate alone, before any run is built.
  try {
    validate(ProfileSpec{1e-3, 1e5, 100, 10});
    ADD_FAILURE() << "a 1e8-bin frame was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "height") << e.what();
  }
}

}  // namespace
}  // namespace chute
