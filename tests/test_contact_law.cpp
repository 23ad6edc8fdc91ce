// The contact law of Silbert et al. 2002, eqs. (3)-(4), against calculations
// written here and independent of the engine's code:
//
// * head-on collisions run through chute::Simulation, against a tight RK4
//   integration of the same normal ODE (restitution and contact duration);
// * the tangential spring: linear growth of F_t with the accumulated u_t,
//   the Coulomb cap, the memory on reversal, u_t carried by a rotating
//   normal, and the torques as (contact point - centre) x force;
// * rotation entering the relative velocity at the contact point.
//
// Conventions tested (DESIGN.md "Physics conventions", contact_law.hpp):
// delta = (d_i + d_j)/2 - |r_i - r_j|, n = (r_i - r_j)/|r_i - r_j|, the factor
// sqrt(delta/d) taken as sqrt(delta d_eff) with d_eff = 2 d_i d_j/(d_i + d_j),
// m_eff = m_i m_j/(m_i + m_j) or the mobile particle's mass against a fixed
// one, torque on i = (-R_i n) x F_t and on j = (+R_j n) x (-F_t).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

#include "chute/box.hpp"
#include "chute/contact_forces.hpp"
#include "chute/contact_law.hpp"
#include "chute/neighbour_list.hpp"
#include "chute/parameters.hpp"
#include "chute/particles.hpp"
#include "chute/scene.hpp"
#include "chute/simulation.hpp"
#include "law_adapter.hpp"

namespace chute {
namespace {

using testing::ContactForce;
using testing::ContactGeometry;
using testing::evaluate;

// ---------------------------------------------------------------------------
// Reference: the normal ODE of a head-on collision, by RK4 with a tiny step.
//
// With x = |r_i - r_j| and delta = d_c - x (d_c = (d_i + d_j)/2), eq. (3)
// along n gives m_eff x'' = sqrt(delta d_eff) (k_n delta - m_eff gamma_n x'),
// i.e.   m_eff delta'' = -sqrt(delta d_eff) (k_n delta + m_eff gamma_n delta').
// Starts at delta = 0 with delta' = v (approach speed) and ends when delta
// returns to 0; the rebound speed is -delta' there.
struct CollisionResult {
  double restitution;  // -delta'(end) / v
  double duration;     // time with delta > 0
  double max_overlap;
};

CollisionResult reference_collision(double v, double m_eff, double d_eff, double k_n, double gamma_n,
                                    double h) {
  auto accel = [&](double delta, double rate) {
    const double hertz = std::sqrt(std::max(delta, 0.0) * d_eff);
    return -hertz * (k_n * delta / m_eff + gamma_n * rate);
  };
  struct State {
    double delta, rate;
  };
  auto rk4 = [&](State s, double step) {
    const double k1x = s.rate, k1v = accel(s.delta, s.rate);
    const double k2x = s.rate + 0.5 * step * k1v, k2v = accel(s.delta + 0.5 * step * k1x, k2x);
    const double k3x = s.rate + 0.5 * step * k2v, k3v = accel(s.delta + 0.5 * step * k2x, k3x);
    const double k4x = s.rate + step * k3v, k4v = accel(s.delta + step * k3x, k4x);
    return State{s.delta + step / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x),
                 s.rate + step / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v)};
  };
  State s{0.0, v};
  double t = 0.0, max_overlap = 0.0;
  for (;;) {
    const State next = rk4(s, h);
    if (next.delta <= 0.0 && next.rate < 0.0) {
      // The root lies inside this step: bisect on the length of one RK4 step.
      double lo = 0.0, hi = h;
      for (int it = 0; it < 60; ++it) {
        const double mid = 0.5 * (lo + hi);
        (rk4(s, mid).delta > 0.0 ? lo : hi) = mid;
      }
      const State end = rk4(s, hi);
      return {-end.rate / v, t + hi, max_overlap};
    }
    s = next;
    t += h;
    max_overlap = std::max(max_overlap, s.delta);
  }
}

// Undamped Hertz: t_c = 2 (delta_max / v) int_0^1 (1 - u^{5/2})^{-1/2} du with
// (2/5) K delta_max^{5/2} = m_eff v^2 / 2, K = k_n sqrt(d_eff); the integral is
// sqrt(pi) Gamma(7/5) / Gamma(9/10).
double hertz_duration_exact(double v, double m_eff, double d_eff, double k_n) {
  const double stiffness = k_n * std::sqrt(d_eff);
  const double delta_max = std::pow(1.25 * m_eff * v * v / stiffness, 0.4);
  const double integral = std::sqrt(std::numbers::pi) * std::tgamma(1.4) / std::tgamma(0.9);
  return 2.0 * delta_max / v * integral;
}

TEST(ReferenceCollision, ReproducesTheExactUndampedHertzDurationAndIsConverged) {
  for (double v : {0.1, 1.0, 10.0}) {
    const CollisionResult r = reference_collision(v, 0.5, 1.0, 2.0e5, 0.0, 1.0e-7);
    const double exact = hertz_duration_exact(v, 0.5, 1.0, 2.0e5);
    EXPECT_NEAR(r.duration, exact, 1e-8 * exact) << "v = " << v;
    EXPECT_NEAR(r.restitution, 1.0, 1e-9) << "v = " << v;
    // Damped: halving the step changes nothing at the level the tests use.
    const CollisionResult a = reference_collision(v, 0.5, 1.0, 2.0e5, 50.0, 1.0e-7);
    const CollisionResult b = reference_collision(v, 0.5, 1.0, 2.0e5, 50.0, 0.5e-7);
    EXPECT_NEAR(a.restitution, b.restitution, 1e-9) << "v = " << v;
    EXPECT_NEAR(a.duration, b.duration, 1e-9) << "v = " << v;
  }
}

// ---------------------------------------------------------------------------
// Head-on collisions through chute::Simulation.

struct Collision {
  double restitution;
  double duration;           // from the exactly known first touch to the extrapolated last
  int contact_steps;         // steps whose end-of-step state had the pair in contact
  Vec3 tangential_velocity;  // of the relative velocity after the collision (should be 0)
  double spin;               // largest |omega| after the collision (should be 0)
};

// Particle a (mobile, id `id_a`) approaches particle b (mobile or fixed) along
// the unit vector `e` (b -> a is +e at the start); both start `gap` apart.
// Masses and speeds are such that the relative approach speed is v.
Collision collide(double v, bool b_fixed, double d_a, double d_b, double m_b, const Vec3& e,
                  bool a_has_lower_id, double gamma_n = 50.0) {
  const double gap = 0.02;
  const double dc = 0.5 * (d_a + d_b);
  const Vec3 centre(5.0, 5.0, 5.0);
  const Vec3 r_a = centre + 0.5 * (dc + gap) * e;
  const Vec3 r_b = centre - 0.5 * (dc + gap) * e;
  const double m_a = 1.0;
  // Zero total momentum for two mobile particles; b at rest when fixed.
  const Vec3 v_a = b_fixed ? Vec3(-v * e) : Vec3(-v * m_b / (m_a + m_b) * e);
  const Vec3 v_b = b_fixed ? Vec3(Vec3::Zero()) : Vec3(v * m_a / (m_a + m_b) * e);

  Particles p;
  const std::int32_t id_a = a_has_lower_id ? 0 : 1, id_b = 1 - id_a;
  p.add(r_b, v_b, Vec3::Zero(), d_b, m_b, b_fixed, id_b);
  p.add(r_a, v_a, Vec3::Zero(), d_a, m_a, false, id_a);
  EngineParameters params;
  params.gravity = 0.0;
  params.contact.gamma_n = gamma_n;
  Simulation sim(p, PeriodicBox{10.0, 10.0}, params, 0.0);
  auto index_of = [&](std::int32_t id) {
    const Particles& q = sim.particles();
    for (std::size_t i = 0; i < q.size(); ++i)
      if (q.id[i] == id) return i;
    ADD_FAILURE() << "no particle " << id;
    return std::size_t{0};
  };

  int contact_steps = 0;
  int after = 0;
  while (after < 20) {
    sim.step();
    if (sim.last_contacts().contact_count > 0) {
      ++contact_steps;
    } else if (contact_steps > 0) {
      ++after;
    }
    if (sim.step_count() > 200000) {
      ADD_FAILURE() << "the collision never ended";
      break;
    }
  }
  const Particles& q = sim.particles();
  const std::size_t a = index_of(id_a), b = index_of(id_b);
  const Vec3 separation = sim.box().separation(q.position[a], q.position[b]);
  const Vec3 v_rel = q.velocity[a] - q.velocity[b];
  const double rebound = v_rel.dot(e);
  // After the contact the pair moves at constant velocity, so the last touch
  // is found exactly by extrapolating the gap back to zero. The first touch
  // is at gap / v: the approach is at constant velocity too.
  const double t_end = sim.time() - (separation.norm() - dc) / rebound;
  Collision c;
  c.restitution = rebound / v;
  c.duration = t_end - gap / v;
  c.contact_steps = contact_steps;
  c.tangential_velocity = v_rel - v_rel.dot(e) * e;
  c.spin = std::max(q.angular_velocity[a].norm(), q.angular_velocity[b].norm());
  return c;
}

// Error budget of the engine (velocity Verlet, dt = 1e-4) against the exact ODE.
//
// 1. Onset and release. The contact starts and ends between two steps, and
//    the damping force m_eff gamma_n sqrt(delta d_eff) delta' rises as
//    sqrt(t) there, which Verlet does not resolve: the whole damping impulse
//    of the first (and the last) step, int_0^dt gamma_n sqrt(d_eff v t) v dt
//    = (2/3) gamma_n sqrt(d_eff v dt) v dt per unit mass, can be misplaced.
//    Twice that, relative to v:   (4/3) gamma_n dt sqrt(d_eff v dt)
//    (7e-5 at v = 1, 2e-4 at v = 10).
// 2. The force uses the half-step velocity v(t + dt/2) (simulation.hpp), so
//    the damping lags by dt/2: the modified equation is
//    x'' = F(x, x') - (dt/2) (dF/dx') x'', i.e. to first order a mass
//    renormalised by 1 - c dt/2, c = gamma_n sqrt(delta d_eff). That scales
//    damping over stiffness by ~ 1 + c dt/4, which moves e by about
//    (1 - e) gamma_n dt sqrt(delta_max d_eff) / 4 (1e-5 at v = 10).
// 3. Verlet's own O((omega dt)^2) error (omega dt = pi dt / t_c < 0.03 for
//    t_c >= 0.0117) shifts e by ~ (1 - e) (omega dt)^2 / 24 < 1e-6.
// The tolerance is the sum of 1 and 2 (3 is negligible); the measured
// differences sit 5-10 times inside it. It still catches a 1 % error in
// gamma_n (2.5e-4 in e at v = 1), any wrong m_eff, d_eff or sqrt(delta).
//
// Duration: the first touch (free flight, gap / v) and the last (the gap
// extrapolated back at the constant rebound velocity) are exact, so what is
// left is the engine's trajectory error: the velocity errors above (~1e-4
// relative) over t_c, i.e. ~1e-4 t_c ~ 0.02 steps. The tolerance, a quarter
// step, still catches a force applied one step late. The count of steps
// with the pair in contact must be the reference duration within 1 step
// (each end rounds to a whole step).
double restitution_tolerance(double v, double d_eff, const CollisionResult& ref, double gamma_n, double dt) {
  return 4.0 / 3.0 * gamma_n * dt * std::sqrt(d_eff * v * dt) +
         (1.0 - ref.restitution) * gamma_n * dt * std::sqrt(ref.max_overlap * d_eff) / 4.0;
}

class HeadOnCollision : public ::testing::TestWithParam<double> {};

TEST_P(HeadOnCollision, TwoFreeParticlesMatchTheReferenceODE) {
  const double v = GetParam();
  const ContactParameters c;
  const double dt = 1.0e-4;
  const Vec3 e = Vec3(0.6, 0.3, 0.2).normalized();  // oblique: all components enter
  const Collision sim = collide(v, false, 1.0, 1.0, 1.0, e, true);
  const CollisionResult ref = reference_collision(v, 0.5, 1.0, c.k_n, c.gamma_n, 1.0e-7);
  const double tol_e = restitution_tolerance(v, 1.0, ref, c.gamma_n, dt);
  std::printf(
      "[ head-on free  ] v = %5.2f  e_engine = %.6f  e_ref = %.6f  diff = %+.2e (tol %.1e)  "
      "t_engine = %.6f  t_ref = %.6f  diff = %+.2f steps  (%d steps in contact)\n",
      v, sim.restitution, ref.restitution, sim.restitution - ref.restitution, tol_e, sim.duration,
      ref.duration, (sim.duration - ref.duration) / dt, sim.contact_steps);
  EXPECT_NEAR(sim.restitution, ref.restitution, tol_e);
  EXPECT_NEAR(sim.duration, ref.duration, 0.25 * dt);
  EXPECT_NEAR(sim.contact_steps * dt, ref.duration, dt);
  // Head-on: no tangential motion and no spin beyond round-off.
  EXPECT_LT(sim.tangential_velocity.norm(), 1e-11 * v);
  EXPECT_LT(sim.spin, 1e-11 * v);
}

TEST_P(HeadOnCollision, AgainstAFixedParticleTheMobileMassIsTheEffectiveMass) {
  const double v = GetParam();
  const ContactParameters c;
  const double dt = 1.0e-4;
  const Vec3 e = Vec3(-0.2, 0.5, 0.8).normalized();
  // The fixed particle's own mass (7) must play no part: m_eff = m_a = 1.
  // Both id orders, so that the fixed particle is once `first` of the pair
  // and once `second`.
  for (bool mobile_first : {true, false}) {
    const Collision sim = collide(v, true, 1.0, 1.0, 7.0, e, mobile_first);
    const CollisionResult ref = reference_collision(v, 1.0, 1.0, c.k_n, c.gamma_n, 1.0e-7);
    const double tol_e = restitution_tolerance(v, 1.0, ref, c.gamma_n, dt);
    std::printf(
        "[ head-on fixed ] v = %5.2f  e_engine = %.6f  e_ref = %.6f  diff = %+.2e (tol %.1e)  "
        "t_engine = %.6f  t_ref = %.6f  diff = %+.2f steps\n",
        v, sim.restitution, ref.restitution, sim.restitution - ref.restitution, tol_e, sim.duration,
        ref.duration, (sim.duration - ref.duration) / dt);
    EXPECT_NEAR(sim.restitution, ref.restitution, tol_e) << "mobile first: " << mobile_first;
    EXPECT_NEAR(sim.duration, ref.duration, 0.25 * dt) << "mobile first: " << mobile_first;
    EXPECT_NEAR(sim.contact_steps * dt, ref.duration, dt);
    EXPECT_LT(sim.tangential_velocity.norm(), 1e-11 * v);
  }
}

TEST_P(HeadOnCollision, UnequalDiametersUseTheHarmonicMeanDiameter) {
  // A unit sphere against a fixed sphere of diameter 2: d_eff = 4/3.
  const double v = GetParam();
  const ContactParameters c;
  const double dt = 1.0e-4;
  const Vec3 e = Vec3(0.0, 0.0, 1.0);
  const Collision sim = collide(v, true, 1.0, 2.0, 8.0, e, true);
  const CollisionResult ref = reference_collision(v, 1.0, 4.0 / 3.0, c.k_n, c.gamma_n, 1.0e-7);
  const double tol_e = restitution_tolerance(v, 4.0 / 3.0, ref, c.gamma_n, dt);
  EXPECT_NEAR(sim.restitution, ref.restitution, tol_e);
  EXPECT_NEAR(sim.duration, ref.duration, 0.25 * dt);
}

INSTANTIATE_TEST_SUITE_P(ImpactSpeeds, HeadOnCollision, ::testing::Values(0.1, 1.0, 3.0, 10.0));

TEST(HeadOnCollision, RestitutionIsNearThePapersValueAndFallsWithSpeed) {
  // Viscoelastic Hertz: 1 - e grows as v^{1/5}. The seed's constants give
  // e_n ~ 0.97-0.98 at v = 1 (the ODE reference says so independently).
  double previous = 1.0;
  for (double v : {0.1, 1.0, 3.0, 10.0}) {
    const Collision sim = collide(v, false, 1.0, 1.0, 1.0, Vec3(1.0, 0.0, 0.0), true);
    EXPECT_LT(sim.restitution, previous) << "v = " << v;
    EXPECT_GT(sim.restitution, 0.9) << "v = " << v;
    previous = sim.restitution;
    if (v == 1.0) {
      EXPECT_GT(sim.restitution, 0.97);
      EXPECT_LT(sim.restitution, 0.98);
    }
  }
}

TEST(HeadOnCollision, UndampedCollisionIsElasticAndLastsTheHertzTime) {
  for (double v : {0.1, 1.0, 10.0}) {
    const Collision sim = collide(v, false, 1.0, 1.0, 1.0, Vec3(0.0, 1.0, 0.0), true, 0.0);
    const double exact = hertz_duration_exact(v, 0.5, 1.0, 2.0e5);
    std::printf("[ undamped      ] v = %5.2f  1 - e_engine = %+.2e  t_engine - t_hertz = %+.3f steps\n", v,
                1.0 - sim.restitution, (sim.duration - exact) / 1.0e-4);
    // Symplectic Verlet returns the energy it borrowed once the pair is apart.
    EXPECT_NEAR(sim.restitution, 1.0, 1e-4) << "v = " << v;
    EXPECT_NEAR(sim.duration, exact, 0.25e-4) << "v = " << v;
  }
}

// ---------------------------------------------------------------------------
// The tangential spring, through HertzianLaw::evaluate.

// A unit vector perpendicular to n.
Vec3 some_tangent(const Vec3& n) { return n.cross(Vec3(0.3, -0.7, 0.2)).normalized(); }

TEST(TangentialSpring, GrowsLinearlyWithTheShearThenSlidesAtTheCoulombLimit) {
  for (double d_eff : {1.0, 4.0 / 3.0, 0.7}) {
    ContactParameters params;
    params.gamma_t = 0.0;
    const HertzianLaw law{params};
    const double dt = 1.0e-4, overlap = 0.01, v_t = 0.8;
    const Vec3 n = Vec3(1.0, 2.0, 2.0) / 3.0;
    const Vec3 t = some_tangent(n);
    ContactGeometry g;
    g.normal = n;
    g.overlap = overlap;
    g.effective_diameter = d_eff;
    g.effective_mass = 0.5;
    g.relative_velocity = v_t * t;  // purely tangential: no normal damping

    // Written out: F_n = sqrt(delta d_eff) k_n delta, F_t = -k_t sqrt(delta d_eff) u_t.
    const double root = std::sqrt(overlap * d_eff);
    const double f_n = root * params.k_n * overlap;
    const double limit = params.mu * f_n;
    const double u_slip = limit / (params.k_t * root);  // u_t at which sliding begins
    const int slip_step = static_cast<int>(std::ceil(u_slip / (v_t * dt)));
    ASSERT_GT(slip_step, 50);  // the linear branch is resolved

    Vec3 u = Vec3::Zero();
    for (int k = 1; k <= 3 * slip_step; ++k) {
      const ContactForce f = evaluate(law, g, u, dt);
      const double u_expected = v_t * k * dt;  // u_t = v_t t, accumulated
      EXPECT_NEAR(f.normal_force, f_n, 1e-12 * f_n);
      EXPECT_NEAR((f.force_on_i - f.tangential_force - f_n * n).norm(), 0.0, 1e-12 * f_n);
      if (params.k_t * root * u_expected <= limit * (1.0 - 1e-12)) {
        const Vec3 expected = -params.k_t * root * u_expected * t;
        ASSERT_NEAR((f.tangential_force - expected).norm(), 0.0, 1e-12 * f_n)
            << "d_eff " << d_eff << " step " << k;
        ASSERT_NEAR((u - u_expected * t).norm(), 0.0, 1e-12 * u_slip) << "step " << k;
      } else if (k > slip_step) {
        ASSERT_NEAR((f.tangential_force + limit * t).norm(), 0.0, 1e-12 * f_n)
            << "d_eff " << d_eff << " step " << k;
        // The spring stretches no further while sliding.
        ASSERT_NEAR((u - u_slip * t).norm(), 0.0, 1e-12 * u_slip) << "step " << k;
      }
    }

    // Reversing the shear unloads the spring from the slip point: F_t
    // falls linearly, crosses zero after u_slip / v_t, and reaches the
    // opposite limit after 2 u_slip / v_t.
    g.relative_velocity = -v_t * t;
    for (int k = 1; k <= 3 * slip_step; ++k) {
      const ContactForce f = evaluate(law, g, u, dt);
      const double u_expected = u_slip - v_t * k * dt;
      if (std::abs(u_expected) * params.k_t * root <= limit * (1.0 - 1e-12)) {
        const Vec3 expected = -params.k_t * root * u_expected * t;
        ASSERT_NEAR((f.tangential_force - expected).norm(), 0.0, 1e-11 * f_n) << "reverse step " << k;
      } else if (k > 2 * slip_step + 1) {
        ASSERT_NEAR((f.tangential_force - limit * t).norm(), 0.0, 1e-12 * f_n) << "reverse step " << k;
      }
    }
  }
}

TEST(TangentialSpring, CoulombLimitUsesTheFullNormalForceDampingIncluded) {
  // Documented choice (contact_law.hpp): |F_t| <= mu |F_n| with F_n including
  // its damping term. An approaching pair (v_n < 0) has the larger F_n.
  const ContactParameters params;
  const HertzianLaw law{params};
  const Vec3 n = Vec3(0.0, 0.6, 0.8);
  const Vec3 t = some_tangent(n);
  for (double v_n : {-0.3, 0.3}) {
    ContactGeometry g{n, 0.004, 1.0, 0.5, Vec3(v_n * n + 5.0 * t)};
    Vec3 u = Vec3::Zero();
    ContactForce f{};
    for (int k = 0; k < 2000; ++k) f = evaluate(law, g, u, 1.0e-4);
    const double root = std::sqrt(0.004);
    const double f_n = root * (params.k_n * 0.004 - 0.5 * params.gamma_n * v_n);
    EXPECT_NEAR(f.normal_force, f_n, 1e-12 * std::abs(f_n));
    EXPECT_NEAR(f.tangential_force.norm(), params.mu * f_n, 1e-12 * f_n) << "v_n " << v_n;
    EXPECT_NEAR(f.tangential_force.normalized().dot(-t), 1.0, 1e-12);
  }
}

// The normal turns about the axis z by a total angle of 90 degrees in N
// small steps, with no relative velocity. A u_t lying in the plane of the
// rotation must turn rigidly with the contact (stay tangent, keep its
// length). A u_t with a component along the rotation axis too stays tangent
// and keeps its length; the split between the components can drift by at
// most the projection loss 1 - cos^N(dtheta) ~ (pi/2)^2 / (2N).
TEST(TangentialSpring, DisplacementStaysInTheTangentPlaneWhenTheNormalRotates) {
  const ContactParameters params;  // Coulomb cap far away: u small
  const HertzianLaw law{params};
  const int steps = 1000;
  const double total = 0.5 * std::numbers::pi;
  auto normal_at = [](double theta) { return Vec3(std::cos(theta), std::sin(theta), 0.0); };
  auto tangent_at = [](double theta) { return Vec3(-std::sin(theta), std::cos(theta), 0.0); };

  for (double axial : {0.0, 1.0}) {
    const double in_plane = 1.0e-4;
    Vec3 u = in_plane * tangent_at(0.0) + axial * in_plane * Vec3(0.0, 0.0, 1.0);
    ContactGeometry g{normal_at(0.0), 0.01, 1.0, 0.5, Vec3::Zero()};
    ContactForce f{};
    // The engine projects u_t onto the new tangent plane: each step keeps the
    // in-plane part's component along the new tangent, cos(d theta) of it,
    // and leaves the part along the rotation axis alone.
    const double shrink = std::cos(total / steps);
    double expected_in_plane = in_plane;
    for (int k = 1; k <= steps; ++k) {
      const double theta = total * k / steps;
      g.normal = normal_at(theta);
      f = evaluate(law, g, u, 1.0e-4);
      expected_in_plane *= shrink;
      ASSERT_NEAR(u.dot(g.normal), 0.0, 1e-15) << "step " << k;
      ASSERT_NEAR(f.tangential_force.dot(g.normal), 0.0, 1e-12 * f.tangential_force.norm());
      ASSERT_NEAR(u.dot(tangent_at(theta)), expected_in_plane, 1e-12 * in_plane) << "step " << k;
      ASSERT_EQ(u.z(), axial * in_plane) << "step " << k;
    }
    const double length = in_plane * std::sqrt(1.0 + axial * axial);
    const Vec3 rigid = in_plane * tangent_at(total) + axial * in_plane * Vec3(0.0, 0.0, 1.0);
    // Against a rigid rotation the in-plane part is short by 1 - cos^N(d theta)
    // ~ total^2 / (2 N), second order in the rotation per step.
    const double drift = total * total / (2.0 * steps) * 1.05;
    EXPECT_NEAR((u - rigid).norm() / length, 0.0, drift) << "axial " << axial;
    // F_t = -k_t sqrt(delta) u_t with the carried u_t.
    EXPECT_NEAR((f.tangential_force + params.k_t * 0.1 * u).norm(), 0.0, 1e-12 * f.tangential_force.norm());
  }
}

// ---------------------------------------------------------------------------
// Forces and torques of one pair through evaluate_pairs + gather_forces.

struct Pair {
  Particles particles;
  PeriodicBox box{10.0, 10.0};
};

// Particle i (id 0, diameter d_i) touches j (id 1, diameter d_j) along n with
// the given overlap; `origin` is j's centre.
Pair make_pair(double d_i, double d_j, const Vec3& n, double overlap, const Vec3& origin, const Vec3& v_i,
               const Vec3& v_j, const Vec3& w_i, const Vec3& w_j, bool j_fixed) {
  Pair pr;
  const Vec3 r_i = origin + (0.5 * (d_i + d_j) - overlap) * n;
  pr.particles.add(origin, v_j, w_j, d_j, d_j * d_j * d_j, j_fixed, 1);
  pr.particles.add(r_i, v_i, w_i, d_i, d_i * d_i * d_i, false, 0);
  for (std::size_t k = 0; k < pr.particles.size(); ++k)
    pr.box.wrap(pr.particles.position[k], pr.particles.image_x[k], pr.particles.image_y[k]);
  return pr;
}

std::size_t index_of(const Particles& p, std::int32_t id) {
  for (std::size_t i = 0; i < p.size(); ++i)
    if (p.id[i] == id) return i;
  ADD_FAILURE() << "no particle " << id;
  return 0;
}

// Surface velocity of a sphere at the point `arm` from its centre.
Vec3 surface_velocity(const Vec3& v, const Vec3& w, const Vec3& arm) { return v + w.cross(arm); }

TEST(PairForces, ForcesAndTorquesMatchLeverArmCrossProducts) {
  const double dt = 1.0e-4;
  const ContactParameters params;  // full damping and friction
  const HertzianLaw law{params};
  const Vec3 n = Vec3(0.3, -0.5, 0.8).normalized();
  // Unequal diameters; the second placement straddles the periodic edge in x and y.
  for (const Vec3& origin : {Vec3(5.0, 5.0, 2.0), Vec3(9.9, 0.05, 2.0)}) {
    for (const auto& [d_i, d_j] : {std::pair{1.0, 1.0}, std::pair{0.8, 1.3}, std::pair{1.25, 0.9}}) {
      const double overlap = 0.006;
      const Vec3 v_i(0.05, 0.02, -0.01), v_j(-0.03, 0.04, 0.02);
      const Vec3 w_i(0.4, -0.2, 0.3), w_j(-0.1, 0.5, 0.2);
      Pair pr = make_pair(d_i, d_j, n, overlap, origin, v_i, v_j, w_i, w_j, false);
      NeighbourList list(0.1);
      list.build(pr.particles, pr.box, {});
      ASSERT_EQ(list.pair_count(), 1u);
      evaluate_pairs(pr.particles, pr.box, list, law.p, dt);
      gather_forces(pr.particles, list);
      const Particles& p = pr.particles;
      const std::size_t i = index_of(p, 0), j = index_of(p, 1);

      // Independent calculation. Contact point, the middle of the overlap:
      // -l_i n from i, +l_j n from j, l = R - delta/2 (paper's eq. 6).
      const double l_i = 0.5 * (d_i - overlap), l_j = 0.5 * (d_j - overlap);
      const Vec3 arm_i = -l_i * n, arm_j = l_j * n;
      const Vec3 v_rel = surface_velocity(v_i, w_i, arm_i) - surface_velocity(v_j, w_j, arm_j);
      const double v_n = v_rel.dot(n);
      const Vec3 v_t = v_rel - v_n * n;
      const double m_i = d_i * d_i * d_i, m_j = d_j * d_j * d_j;
      const double m_eff = m_i * m_j / (m_i + m_j);
      const double d_eff = 2.0 * d_i * d_j / (d_i + d_j);
      const double root = std::sqrt(overlap * d_eff);
      const double f_n = root * (params.k_n * overlap - m_eff * params.gamma_n * v_n);
      const Vec3 u_t = v_t * dt;  // first step of a fresh contact
      const Vec3 f_t = -root * (params.k_t * u_t + m_eff * params.gamma_t * v_t);
      ASSERT_LT(f_t.norm(), params.mu * f_n);  // sticking: the formula above holds
      const Vec3 f_i = f_n * n + f_t;
      const Vec3 tau_i = arm_i.cross(f_i);   // (contact point - centre) x force on i
      const Vec3 tau_j = arm_j.cross(-f_i);  // and on j, which receives -f_i

      const double scale = f_i.norm();
      EXPECT_NEAR((p.force[i] - f_i).norm(), 0.0, 1e-12 * scale) << d_i << " " << d_j;
      EXPECT_NEAR((p.force[j] + f_i).norm(), 0.0, 1e-12 * scale) << d_i << " " << d_j;
      EXPECT_NEAR((p.torque[i] - tau_i).norm(), 0.0, 1e-12 * scale) << d_i << " " << d_j;
      EXPECT_NEAR((p.torque[j] - tau_j).norm(), 0.0, 1e-12 * scale) << d_i << " " << d_j;
      // The same in the paper's form: torque = -(1/2)|r_ij| n x F_t for equal spheres.
      EXPECT_NEAR((p.torque[i] + l_i * n.cross(f_t)).norm(), 0.0, 1e-12 * scale);
      EXPECT_NEAR((p.torque[j] + l_j * n.cross(f_t)).norm(), 0.0, 1e-12 * scale);
      EXPECT_GT(p.torque[i].norm(), 1e-3 * scale);  // the check is not vacuous
    }
  }
}

TEST(PairForces, ShearOfAnUnequalPairIsLinearThenCappedWithTheTorquesFollowing) {
  // A pair at fixed positions, given a constant relative tangential velocity
  // (j fixed in place, so only i's velocity matters; m_eff = m_i), gamma_t = 0.
  const double dt = 1.0e-4;
  ContactParameters params;
  params.gamma_t = 0.0;
  const HertzianLaw law{params};
  const double d_i = 0.8, d_j = 1.4, overlap = 0.008, v_t = 0.5;
  const Vec3 n = Vec3(-0.4, 0.1, 0.9).normalized();
  const Vec3 t = some_tangent(n);
  Pair pr = make_pair(d_i, d_j, n, overlap, Vec3(3.0, 7.0, 1.0), v_t * t, Vec3::Zero(), Vec3::Zero(),
                      Vec3::Zero(), true);
  NeighbourList list(0.1);
  list.build(pr.particles, pr.box, {});
  ASSERT_EQ(list.pair_count(), 1u);
  const Particles& p = pr.particles;
  const std::size_t i = index_of(p, 0);

  const double d_eff = 2.0 * d_i * d_j / (d_i + d_j);
  const double root = std::sqrt(overlap * d_eff);
  const double f_n = root * params.k_n * overlap;
  const double limit = params.mu * f_n;
  bool slid = false;
  for (int k = 1; k <= 1000; ++k) {
    evaluate_pairs(pr.particles, pr.box, list, law.p, dt);
    gather_forces(pr.particles, list);
    const double linear = params.k_t * root * v_t * k * dt;  // |F_t| if still sticking
    const Vec3 f_t = -std::min(linear, limit) * t;
    slid |= linear > limit;
    const Vec3 f_i = f_n * n + f_t;
    ASSERT_NEAR((p.force[i] - f_i).norm(), 0.0, 1e-12 * f_n) << "step " << k;
    ASSERT_NEAR((p.torque[i] - (-0.5 * (d_i - overlap) * n).cross(f_i)).norm(), 0.0, 1e-12 * f_n)
        << "step " << k;
    // The stored u_t: v_t t while sticking, then frozen at the slip point.
    const double u_expected = std::min(linear, limit) / (params.k_t * root);
    ASSERT_NEAR((list.tangential_displacement[0] - u_expected * t).norm(), 0.0, 1e-12 * u_expected);
  }
  EXPECT_TRUE(slid);
}

TEST(PairForces, ASpinningParticleFeelsFrictionAgainstItsSurfaceVelocity) {
  // Mobile i spins with omega (no translation) against fixed j. Its surface at
  // the contact moves with omega x (-l_i n), l_i = R_i - delta/2; friction
  // opposes that, and the torque opposes the spin's part normal to n (the
  // part along n, a twist, gets no torque in this model).
  const double dt = 1.0e-4;
  const ContactParameters params;
  const HertzianLaw law{params};
  const double d_i = 1.1, d_j = 1.0, overlap = 0.005;
  const Vec3 n = Vec3(0.2, 0.3, 0.93).normalized();
  const Vec3 omega(1.5, -0.7, 2.0);
  Pair pr = make_pair(d_i, d_j, n, overlap, Vec3(4.0, 4.0, 0.0), Vec3::Zero(), Vec3::Zero(), omega,
                      Vec3::Zero(), true);
  NeighbourList list(0.1);
  list.build(pr.particles, pr.box, {});
  evaluate_pairs(pr.particles, pr.box, list, law.p, dt);
  gather_forces(pr.particles, list);
  const Particles& p = pr.particles;
  const std::size_t i = index_of(p, 0);

  const double R_i = 0.5 * d_i;
  const double l_i = R_i - 0.5 * overlap;
  const Vec3 surface = omega.cross(-l_i * n);  // tangential already
  const Vec3 f_t = p.force[i] - p.force[i].dot(n) * n;
  EXPECT_NEAR(f_t.normalized().dot(-surface.normalized()), 1.0, 1e-12);
  // Magnitude: u_t = v_s dt after one step, m_eff = m_i.
  const double m_i = d_i * d_i * d_i, d_eff = 2.0 * d_i * d_j / (d_i + d_j);
  const double root = std::sqrt(overlap * d_eff);
  const double expected = root * (params.k_t * dt + m_i * params.gamma_t) * surface.norm();
  EXPECT_NEAR(f_t.norm(), expected, 1e-12 * expected);
  // No normal velocity: the normal force is the elastic one only.
  EXPECT_NEAR(p.force[i].dot(n), root * params.k_n * overlap, 1e-9);
  const Vec3 omega_perp = omega - omega.dot(n) * n;
  EXPECT_NEAR(p.torque[i].normalized().dot(-omega_perp.normalized()), 1.0, 1e-12);
  EXPECT_NEAR(p.torque[i].norm(), l_i * f_t.norm(), 1e-12 * l_i * f_t.norm());

  // Through the integrator: i rests on j under gravity at its equilibrium
  // overlap, spinning about x (and twisting about the normal z). It slides
  // at once (u_t reaches the slip point in ~11 steps), so the friction torque
  // is R mu m g and the spin about x falls at the rate R mu m g / I, I = m d^2/10,
  // until the slip stops (at t = R w / (mu g (1 + m R^2 / I)) = 0.31).
  // The twist about the normal feels no torque while n stays along z; as i
  // slides off the top (~0.01 d in 0.2 tau) n tilts by ~0.01 and couples in
  // at second order (measured 5e-6), far below the 0.45 lost about x.
  {
    const double delta_eq = std::pow(m_i / (params.k_n * std::sqrt(d_eff)), 2.0 / 3.0);
    Particles start;
    start.add(Vec3(4.0, 4.0, 0.0), Vec3::Zero(), Vec3::Zero(), d_j, 1.0, true, 1);
    start.add(Vec3(4.0, 4.0, 0.5 * (d_i + d_j) - delta_eq), Vec3::Zero(), Vec3(1.0, 0.0, 0.4), d_i, m_i,
              false, 0);
    Simulation sim(start, PeriodicBox{10.0, 10.0}, EngineParameters{}, 0.0);
    const double inertia = 0.1 * m_i * d_i * d_i;
    const double rate = R_i * params.mu * m_i / inertia;
    sim.run(2000);
    const double t_run = sim.time();
    const Vec3 w = sim.particles().angular_velocity[index_of(sim.particles(), 0)];
    std::printf(
        "[ spin decay    ] omega after %.2f tau: (%.6f, %.3g, %.15f), sliding friction predicts w_x = %.6f\n",
        t_run, w.x(), w.y(), w.z(), 1.0 - rate * t_run);
    EXPECT_NEAR(1.0 - w.x(), rate * t_run, 0.03 * rate * t_run);
    EXPECT_NEAR(w.z(), 0.4, 1e-4);
  }
}

// ---------------------------------------------------------------------------
// The contact loop over a whole flowing pile against the scalar law pair by
// pair. The loop skips pairs that were apart at the list's build and cannot
// touch now; every pair, skipped or not, must hold what the law gives it.

// Each law the loop is compiled for: Hertz and linear, with and without
// friction (no history), with per-pair constants (polydisperse) and with
// the shared ones (monodisperse).
struct LoopCase {
  ContactLaw law;
  double mu;
  double polydispersity;
};

class ContactLoop : public ::testing::TestWithParam<LoopCase> {};

// The scalar law the case selects, on one contact.
ContactForce scalar_law(const ContactParameters& p, const ContactGeometry& g, Vec3& u, double dt) {
  return with_law(p, [&](const auto& law) { return evaluate(law, g, u, dt); });
}

TEST_P(ContactLoop, EveryPairOfAFlowingPileHoldsWhatTheScalarLawGives) {
  SceneSpec spec;
  spec.length_x = 10.0;
  spec.length_y = 6.0;
  spec.pile_count = 400;
  spec.tilt_deg = 30.0;
  spec.polydispersity = GetParam().polydispersity;
  spec.engine.contact.law = GetParam().law;
  spec.engine.contact.mu = GetParam().mu;
  Simulation sim = build_scene(spec);
  sim.run(10000);  // 1 tau: flowing
  const ContactParameters& law = spec.engine.contact;
  const bool frictional = GetParam().mu > 0.0;
  ASSERT_EQ(sim.neighbour_list().keeps_history(), frictional);
  ASSERT_EQ(sim.neighbour_list().has_shared_constants(), GetParam().polydispersity == 0.0);
  const double dt = spec.engine.time_step;
  std::size_t touching = 0, formed_since_build = 0, apart = 0;
  for (int check = 0; check < 60; ++check) {
    sim.run(23);
    const Particles& p = sim.particles();
    const PeriodicBox& box = sim.box();
    NeighbourList list = sim.neighbour_list();  // a copy, evaluated once more below
    const std::vector<Vec3> history_before = list.tangential_displacement;
    ASSERT_EQ(history_before.size(), frictional ? list.pair_count() : 0u);
    evaluate_pairs(p, box, list, law, dt);
    for (std::size_t k = 0; k < list.pair_count(); ++k) {
      const std::size_t i = list.first[k], j = list.second[k];
      const PairResult& r = list.result[k];
      const Vec3 r_ij = box.wrapped_separation(p.position[i], p.position[j]);
      const double distance = r_ij.norm();
      const double d_i = p.diameter[i], d_j = p.diameter[j];
      const double overlap = 0.5 * (d_i + d_j) - distance;
      if (!(overlap > 0.0)) {
        ++apart;
        ASSERT_EQ(r.force_on_first, Vec3::Zero()) << "pair " << k;
        ASSERT_EQ(r.normal_cross_tangential, Vec3::Zero()) << "pair " << k;
        ASSERT_EQ(r.overlap, 0.0) << "pair " << k;
        if (frictional) {
          ASSERT_EQ(list.tangential_displacement[k], Vec3::Zero()) << "pair " << k;
        }
        continue;
      }
      ++touching;
      if (k >= list.contact_pairs_at_build()) ++formed_since_build;  // through the loop's skipping path
      ContactGeometry g;
      g.normal = r_ij / distance;
      g.overlap = overlap;
      g.effective_diameter = 2.0 * d_i * d_j / (d_i + d_j);
      const double m_i = p.mass[i], m_j = p.mass[j];
      g.effective_mass = p.is_fixed(i) ? m_j : p.is_fixed(j) ? m_i : m_i * m_j / (m_i + m_j);
      const double l_i = 0.5 * (d_i - overlap), l_j = 0.5 * (d_j - overlap);
      g.relative_velocity = (p.velocity[i] + p.angular_velocity[i].cross(-l_i * g.normal)) -
                            (p.velocity[j] + p.angular_velocity[j].cross(l_j * g.normal));
      Vec3 u = frictional ? history_before[k] : Vec3::Zero();
      const ContactForce f = scalar_law(law, g, u, dt);
      if (!frictional) {
        ASSERT_EQ(f.tangential_force, Vec3::Zero());
      }
      const double scale = f.force_on_i.norm();
      ASSERT_GT(scale, 0.0);
      ASSERT_NEAR(r.overlap, overlap, 1e-12) << "pair " << k;
      ASSERT_NEAR((r.force_on_first - f.force_on_i).norm(), 0.0, 1e-9 * scale) << "pair " << k;
      ASSERT_NEAR((r.normal_cross_tangential - g.normal.cross(f.tangential_force)).norm(), 0.0, 1e-9 * scale)
          << "pair " << k;
      if (frictional) {
        ASSERT_NEAR((list.tangential_displacement[k] - u).norm(), 0.0, 1e-9 * (u.norm() + 1e-12))
            << "pair " << k;
      }
    }
  }
  // The check covers contacts that persist, contacts formed since the build
  // and pairs apart (a frictionless pile flows looser: fewer contacts).
  EXPECT_GT(touching, 60u * (frictional ? 300u : 80u));
  EXPECT_GT(formed_since_build, 60u);
  EXPECT_GT(apart, 60u * 100u);
}

INSTANTIATE_TEST_SUITE_P(Laws, ContactLoop,
                         ::testing::Values(LoopCase{ContactLaw::hertz, 0.5, 0.1},
                                           LoopCase{ContactLaw::hertz, 0.5, 0.0},
                                           LoopCase{ContactLaw::hertz, 0.0, 0.1},
                                           LoopCase{ContactLaw::linear, 0.5, 0.1},
                                           LoopCase{ContactLaw::linear, 0.0, 0.0}),
                         [](const ::testing::TestParamInfo<LoopCase>& c) {
                           return to_string(c.param.law) +
                                  (c.param.mu > 0.0 ? "Frictional" : "Frictionless") +
                                  (c.param.polydispersity > 0.0 ? "Polydisperse" : "Monodisperse");
                         });

}  // namespace
}  // namespace chute
