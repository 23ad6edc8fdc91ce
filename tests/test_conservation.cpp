// Conservation laws of the integrated dynamics, each against a quantity
// computed here from the particles' state:
//
// * energy: with every dissipative term off (gamma_n = gamma_t = 0, mu = 0),
//   kinetic + rotational + gravitational + Hertz elastic energy is a
//   constant of the motion, which velocity Verlet keeps up to a bounded
//   O(dt^2) fluctuation; a pile flowing down a tilted rough base for 1e5
//   steps must neither drift nor jump;
// * linear momentum: with gravity off and no base, sum m v changes only by
//   round-off whatever the friction and damping, since every pair force acts
//   on both particles with opposite signs;
// * angular momentum about a fixed point: see the test's comment.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <vector>

#include "chute/box.hpp"
#include "chute/neighbour_list.hpp"
#include "chute/parameters.hpp"
#include "chute/particles.hpp"
#include "chute/random.hpp"
#include "chute/rough_base.hpp"
#include "chute/scene.hpp"
#include "chute/simulation.hpp"
#include "small_pile.hpp"

namespace chute {
namespace {

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// Energies recomputed here from the state, independently of Simulation::energies():
// kinetic m v^2/2 + I w^2/2 (I = m d^2/10), gravitational -m g . r_unwrapped,
// and the Hertz potential int_0^delta k_n sqrt(d_eff s) s ds = (2/5) k_n sqrt(d_eff) delta^{5/2}
// for every pair in contact (each pair once, base pairs included).
double total_energy_here(const Simulation& sim) {
  const Particles& p = sim.particles();
  const PeriodicBox& box = sim.box();
  const Vec3 g = sim.gravity();
  double e = 0.0;
  for (std::size_t i = p.fixed_count; i < p.size(); ++i) {
    const double m = p.mass[i], d = p.diameter[i];
    e +=
        0.5 * m * p.velocity[i].squaredNorm() + 0.5 * (0.1 * m * d * d) * p.angular_velocity[i].squaredNorm();
    const Vec3 r(p.position[i].x() + p.image_x[i] * box.length_x,
                 p.position[i].y() + p.image_y[i] * box.length_y, p.position[i].z());
    e -= m * g.dot(r);
  }
  const double k_n = sim.parameters().contact.k_n;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = std::max(i + 1, p.fixed_count); j < p.size(); ++j) {
      const double dc = 0.5 * (p.diameter[i] + p.diameter[j]);
      const double delta = dc - box.separation(p.position[i], p.position[j]).norm();
      if (delta <= 0.0) continue;
      const double d_eff = 2.0 * p.diameter[i] * p.diameter[j] / (p.diameter[i] + p.diameter[j]);
      e += 0.4 * k_n * std::sqrt(d_eff) * std::pow(delta, 2.5);
    }
  return e;
}

// Bound. Velocity Verlet conserves a shadow energy H + O(dt^2); the true
// energy fluctuates by ~ (omega dt)^2 / 4 of the elastic energy in the
// contacts (omega the contact frequency, omega dt ~ 0.02-0.03 for the
// contacts of a pile at dt = 1e-4), with no secular drift. Here the elastic
// energy is ~10, so ~1e-3 is expected; measured: max |E - E0| = 9e-4 and a
// drift (mean of the last tenth minus the first) of -5e-4, with the
// kinetic energy growing to ~1e3 as the pile accelerates.
// Bounds: |E - E0| < 1e-5 of the largest kinetic energy (1e-2 here) and
// |drift| < 5e-6 of it: 10 times the measured values, yet far below what a
// real bug costs: one miscounted periodic wrap is m g sin(theta) L_x = 2.5,
// a lost contact up to its elastic energy (~1e-2 - 1), a force inconsistent
// with the Hertz potential (e.g. without its sqrt(delta d_eff)) a large
// fraction of the elastic energy ~10, a non-symplectic update a drift that
// grows with the run.
TEST(EnergyConservation, FrictionlessUndampedPileOnATiltedRoughBase) {
  const auto start = std::chrono::steady_clock::now();
  // A settled pile of 300 on a 6 x 6 monolayer, built with the seed's law...
  SceneSpec spec = testing::small_pile(300, 6.0, 6.0);
  spec.tilt_deg = 0.0;
  spec.seed = 5;
  const Simulation settled = build_scene(spec);
  const double build_s = seconds_since(start);

  // ...then run with every dissipative term off, tilted to 25 degrees so that
  // the frictionless pile accelerates down the slope, crosses the periodic
  // edge in x many times and keeps colliding with the rough base.
  EngineParameters conservative;
  conservative.contact.gamma_n = 0.0;
  conservative.contact.gamma_t = 0.0;
  conservative.contact.mu = 0.0;
  Simulation sim(settled.particles(), settled.box(), conservative, 25.0);

  const double e0 = sim.energies().total();
  const double e0_here = total_energy_here(sim);
  const std::int64_t steps = 100000, every = 500;
  double worst = 0.0, kinetic_max = 0.0;
  std::vector<double> trace;
  std::int64_t wraps = 0;
  for (std::int64_t s = 0; s < steps; s += every) {
    sim.run(every);
    const Energies e = sim.energies();
    worst = std::max(worst, std::abs(e.total() - e0));
    kinetic_max = std::max(kinetic_max, e.kinetic_translational + e.kinetic_rotational);
    trace.push_back(e.total() - e0);
  }
  for (std::size_t i = sim.particles().fixed_count; i < sim.particles().size(); ++i)
    wraps += std::abs(sim.particles().image_x[i]);
  const double e1_here = total_energy_here(sim);
  const Energies e_end = sim.energies();
  // Drift: the mean of the last tenth of the trace minus that of the first tenth.
  const std::size_t tenth = trace.size() / 10;
  double head = 0.0, tail = 0.0;
  for (std::size_t k = 0; k < tenth; ++k) {
    head += trace[k] / static_cast<double>(tenth);
    tail += trace[trace.size() - 1 - k] / static_cast<double>(tenth);
  }
  std::printf("[ energy ] build %.1f s, run %.1f s; N = %zu mobile, %zu base; periodic wraps in x: %lld\n",
              build_s, seconds_since(start) - build_s, sim.particles().mobile_count(),
              sim.particles().fixed_count, static_cast<long long>(wraps));
  std::printf("[ energy ] E0 = %.6f, kinetic max = %.3f, final kinetic = %.3f, elastic = %.3g\n", e0,
              kinetic_max, e_end.kinetic_translational + e_end.kinetic_rotational, e_end.elastic);
  std::printf("[ energy ] max |E - E0| = %.3e (%.2e of max kinetic), drift = %.3e (%.2e)\n", worst,
              worst / kinetic_max, tail - head, (tail - head) / kinetic_max);
  std::printf("[ energy ] independent recount: start %.3e, end %.3e off the engine's\n", e0_here - e0,
              e1_here - e_end.total());

  EXPECT_EQ(sim.step_count(), steps);
  EXPECT_GT(wraps, 100) << "the pile should flow across the periodic edge";
  // From rest (settled: < 1e-6 per particle) to well over 1 m g d per particle.
  EXPECT_GT(kinetic_max, 300.0) << "the pile should accelerate down the slope";
  EXPECT_LT(worst, 1e-5 * kinetic_max);
  EXPECT_LT(std::abs(tail - head), 5e-6 * kinetic_max);
  // The engine's energies() against the recount written here.
  EXPECT_NEAR(e0_here, e0, 1e-9 * std::abs(e0));
  EXPECT_NEAR(e1_here, e_end.total(), 1e-9 * std::abs(e0));
}

// A settled polydisperse pile (diameters in [0.8, 1.2], volume fraction
// ~0.6, ~540 contacts among 300 particles) built on a 6 x 6 monolayer by
// build_scene, lifted off its base: the base is dropped and the ids are
// renumbered 0..N-1. Built once for the tests below.
const Particles& settled_polydisperse_pile() {
  static const Particles pile = [] {
    SceneSpec spec = testing::small_pile(300, 6.0, 6.0);
    spec.polydispersity = 0.2;
    spec.tilt_deg = 0.0;
    spec.seed = 3;
    const Simulation sim = build_scene(spec);
    const Particles& q = sim.particles();
    std::vector<std::size_t> mobile;
    for (std::size_t i = q.fixed_count; i < q.size(); ++i) mobile.push_back(i);
    std::sort(mobile.begin(), mobile.end(), [&](std::size_t a, std::size_t b) { return q.id[a] < q.id[b]; });
    Particles p;
    std::int32_t id = 0;
    for (std::size_t i : mobile)
      p.add(q.position[i], Vec3::Zero(), Vec3::Zero(), q.diameter[i], q.mass[i], false, id++);
    return p;
  }();
  return pile;
}

// The pile shifted by `shift`, with random velocities (rms `speed` per
// component) and spins (rms `spin`).
Particles stirred(Particles p, const Vec3& shift, double speed, double spin, std::uint64_t seed) {
  Random random(seed);
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.position[i] += shift;
    p.velocity[i] = speed * Vec3(random.normal(), random.normal(), random.normal());
    p.angular_velocity[i] = spin * Vec3(random.normal(), random.normal(), random.normal());
  }
  return p;
}

struct Momenta {
  Vec3 linear = Vec3::Zero();
  Vec3 angular = Vec3::Zero();  // about `centre`: sum r x m v + I w
  double linear_scale = 0.0;    // sum |m v|
  double angular_scale = 0.0;   // sum |r x m v| + |I w|
};

Momenta momenta(const Particles& p, const Vec3& centre) {
  Momenta m;
  for (std::size_t i = p.fixed_count; i < p.size(); ++i) {
    const Vec3 mv = p.mass[i] * p.velocity[i];
    const Vec3 orbital = (p.position[i] - centre).cross(mv);
    const Vec3 spin = 0.1 * p.mass[i] * p.diameter[i] * p.diameter[i] * p.angular_velocity[i];
    m.linear += mv;
    m.angular += orbital + spin;
    m.linear_scale += mv.norm();
    m.angular_scale += orbital.norm() + spin.norm();
  }
  return m;
}

// Linear momentum. With gravity off and no base, every force is a pair force
// applied as +f to one particle and -f to the other, so sum m v is constant
// up to the rounding of the per-particle sums and of the kicks: per step
// ~ eps x (sum of |F| dt and of |m v|), a random walk over the steps. For
// 300 particles and 2e4 steps: sqrt(2e4 x 300) x 1e-16 ~ 2.5e-13 of sum |m v|.
// Bound: 1e-11 of the initial sum |m v| (the measured value is ~1e-15); a
// force applied to one partner only or with a wrong sign, a periodic image
// taken differently for the two partners, or a wrong mass in the kick
// breaks it by many orders.
//
// The pile starts dense (~540 contacts among 300) and, laterally confined by
// the periodic 6 x 6 box, can only expand in z: cohesionless and stirred, it
// turns into a dense granular gas with ~40 contacts at any time (each
// lasting ~150 steps, sticking and sliding), contacts straddle the periodic
// edges and particles wrap, exercising the minimum image.
TEST(MomentumConservation, LinearMomentumOfADensePeriodicPileWithFrictionAndDamping) {
  const auto start = std::chrono::steady_clock::now();
  const PeriodicBox box{6.0, 6.0};
  EngineParameters params;  // the seed's law: full friction and damping
  params.gravity = 0.0;
  Simulation sim(stirred(settled_polydisperse_pile(), Vec3::Zero(), 0.3, 2.0, 11), box, params, 0.0);
  const Momenta m0 = momenta(sim.particles(), Vec3::Zero());
  const double kinetic0 = sim.energies().kinetic_translational + sim.energies().kinetic_rotational;
  double worst = 0.0;
  std::size_t contacts_seen = 0;
  const std::int64_t steps = 20000;
  for (std::int64_t s = 0; s < steps; ++s) {
    sim.step();
    contacts_seen += sim.last_contacts().contact_count;
    if (s % 100 == 99)
      worst = std::max(worst, (momenta(sim.particles(), Vec3::Zero()).linear - m0.linear).norm());
  }
  std::int64_t wraps = 0;
  for (std::size_t i = 0; i < sim.particles().size(); ++i)
    wraps += std::abs(sim.particles().image_x[i]) + std::abs(sim.particles().image_y[i]);
  const double kinetic1 = sim.energies().kinetic_translational + sim.energies().kinetic_rotational;
  std::printf(
      "[ linear momentum ] %.1f s; mean contacts per step %.0f; wraps %lld; kinetic energy %.3g -> %.3g\n",
      seconds_since(start), static_cast<double>(contacts_seen) / steps, static_cast<long long>(wraps),
      kinetic0, kinetic1);
  std::printf("[ linear momentum ] max |P - P0| = %.2e (%.2e of sum|mv| = %.3g)\n", worst,
              worst / m0.linear_scale, m0.linear_scale);
  EXPECT_GT(contacts_seen, static_cast<std::size_t>(steps) * 20) << "too few contacts to test anything";
  EXPECT_GT(wraps, 0);
  EXPECT_LT(kinetic1, 0.5 * kinetic0) << "friction and damping should have acted";
  EXPECT_LT(worst, 1e-11 * m0.linear_scale);
}

// Angular momentum. "L about the centre is constant" needs a cloud that
// never reaches a periodic edge (the wrap shifts r by L_x, and contacts act
// across it): the dense pile is moved into a 40 x 40 box, where it comes
// apart freely (it starts dense, ~540 contacts, and disperses within ~0.3 tau:
// cohesionless and unconfined) without wrapping (checked).
// Each contact's forces have zero total moment only if the tangential force
// acts at the same point on both spheres with lever arms adding up to
// |r_ij|: r_i x F + r_j x (-F) + (-l_i n) x F_t + (l_j n) x (-F_t)
// = (|r_ij| - l_i - l_j) n x F_t. With the engine's levers (the middle of
// the overlap, the paper's eq. 6) it vanishes; with full radii it would be
// -delta n x F_t, and |L - L0| would grow to ~1e-2 here (measured), 1e9
// times the bound. The bound 1e-11 of sum |r x m v| + |I w| leaves margin
// over the ~1e-13 round-off; a wrong sign of either torque, a wrong inertia
// in the kick or unpaired forces break it by orders of magnitude.
TEST(MomentumConservation, AngularMomentumOfAnIsolatedCloudWithFrictionAndDampingIsConserved) {
  const auto start = std::chrono::steady_clock::now();
  const PeriodicBox box{40.0, 40.0};
  const Vec3 centre(20.0, 20.0, 20.0);
  const Particles& pile = settled_polydisperse_pile();
  Vec3 mean = Vec3::Zero();
  for (const Vec3& r : pile.position) mean += r / static_cast<double>(pile.size());
  EngineParameters params;  // the seed's law: full friction and damping
  params.gravity = 0.0;
  Simulation sim(stirred(pile, centre - mean, 0.3, 2.0, 12), box, params, 0.0);

  const Momenta m0 = momenta(sim.particles(), centre);
  double worst_linear = 0.0, worst_angular = 0.0;
  std::size_t contacts_seen = 0;
  const std::int64_t steps = 20000;
  for (std::int64_t s = 0; s < steps; ++s) {
    sim.step();
    contacts_seen += sim.last_contacts().contact_count;
    if (s % 100 == 99) {
      const Momenta m = momenta(sim.particles(), centre);
      worst_linear = std::max(worst_linear, (m.linear - m0.linear).norm());
      worst_angular = std::max(worst_angular, (m.angular - m0.angular).norm());
    }
  }

  std::int64_t wraps = 0;
  for (std::size_t i = 0; i < sim.particles().size(); ++i)
    wraps += std::abs(sim.particles().image_x[i]) + std::abs(sim.particles().image_y[i]);

  std::printf("[ angular momentum ] %.1f s; mean contacts per step %.0f (contact-steps %zu)\n",
              seconds_since(start), static_cast<double>(contacts_seen) / steps, contacts_seen);
  std::printf("[ angular momentum ] linear: max |P - P0| = %.2e (%.2e of sum|mv|)\n", worst_linear,
              worst_linear / m0.linear_scale);
  std::printf("[ angular momentum ] max |L - L0| = %.3e (%.2e of its scale %.3g)\n", worst_angular,
              worst_angular / m0.angular_scale, m0.angular_scale);

  EXPECT_EQ(wraps, 0) << "the cloud reached a periodic edge: orbital L is then not comparable";
  EXPECT_GT(contacts_seen, 200000u) << "too few contacts to test anything";
  EXPECT_LT(worst_linear, 1e-11 * m0.linear_scale);
  EXPECT_LT(worst_angular, 1e-11 * m0.angular_scale);
}

}  // namespace
}  // namespace chute
