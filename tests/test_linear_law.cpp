// The linear spring-dashpot law (Silbert et al. 2001; LAMMPS'
// gran/hooke/history) against its analytic results, and what a scene
// without friction or with alike particles no longer pays for:
//
// * head-on, the law is a damped oscillator m_eff x'' + m_eff gamma_n x' +
//   k_n x = 0: the contact lasts t_c = pi / omega with omega^2 = k_n / m_eff
//   - gamma_n^2 / 4, and e_n = exp(-gamma_n t_c / 2), the same at every
//   impact speed, sphere against sphere (m_eff = m / 2) and against a fixed
//   sphere (m_eff = m);
// * undamped, kinetic + elastic energy (k_n delta^2 / 2) is constant through
//   the collision, up to Verlet's O(dt^2) fluctuation;
// * the tangential spring: F_t = -k_t u_t while |F_t| < mu |F_n|, then slides;
// * frictionless (mu = 0): no history is kept, and a sphere's spin and
//   tangential velocity survive a collision untouched.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "chute/errors.hpp"
#include "chute/parameters.hpp"
#include "chute/particles.hpp"
#include "chute/simulation.hpp"
#include "head_on.hpp"
#include "law_adapter.hpp"

namespace chute {
namespace {

ContactParameters linear_contact() {
  ContactParameters c;
  c.law = ContactLaw::linear;
  return c;
}

struct Analytic {
  double restitution, duration;
};
Analytic damped_oscillator(const ContactParameters& c, double m_eff) {
  const double omega = std::sqrt(c.k_n / m_eff - 0.25 * c.gamma_n * c.gamma_n);
  const double t_c = std::numbers::pi / omega;
  return {std::exp(-0.5 * c.gamma_n * t_c), t_c};
}

EngineParameters fine_steps(const ContactParameters& c) {
  EngineParameters p;
  p.contact = c;
  p.time_step = 2.0e-6;  // omega dt ~ 1e-3: the discretisation is far below the tolerances
  return p;
}

class LinearHeadOn : public ::testing::TestWithParam<double> {};

TEST_P(LinearHeadOn, TwoFreeSpheresMatchTheDampedOscillatorAtEverySpeed) {
  const double v = GetParam();
  const ContactParameters c = linear_contact();
  const Analytic exact = damped_oscillator(c, 0.5);  // two unit masses
  const testing::HeadOn sim = testing::head_on_collision(fine_steps(c), v);
  EXPECT_NEAR(sim.restitution, exact.restitution, 2e-4) << "v = " << v;
  EXPECT_NEAR(sim.duration / exact.duration, 1.0, 1e-3) << "v = " << v;
  // The seed's values give e_n ~ 0.88 and t_c ~ 5e-3 tau.
  EXPECT_NEAR(exact.restitution, 0.883, 0.001);
  EXPECT_NEAR(exact.duration, 4.97e-3, 0.01e-3);
}

TEST_P(LinearHeadOn, AgainstAFixedSphereTheMobileMassIsTheEffectiveMass) {
  const double v = GetParam();
  const ContactParameters c = linear_contact();
  const Analytic exact = damped_oscillator(c, 1.0);
  const testing::HeadOn sim = testing::head_on_collision(fine_steps(c), v, true);
  EXPECT_NEAR(sim.restitution, exact.restitution, 2e-4) << "v = " << v;
  EXPECT_NEAR(sim.duration / exact.duration, 1.0, 1e-3) << "v = " << v;
}

INSTANTIATE_TEST_SUITE_P(ImpactSpeeds, LinearHeadOn, ::testing::Values(0.1, 1.0, 3.0));

TEST(LinearLaw, UndampedCollisionKeepsKineticPlusSpringEnergy) {
  ContactParameters c = linear_contact();
  c.gamma_n = c.gamma_t = 0.0;
  EngineParameters p = fine_steps(c);
  p.time_step = 1.0e-5;
  p.gravity = 0.0;
  const double v = 1.0;
  Particles q;
  q.add(Vec3(5.0, 5.0, 5.0), Vec3(0.5 * v, 0, 0), Vec3::Zero(), 1.0, 1.0, false, 0);
  q.add(Vec3(6.01, 5.0, 5.0), Vec3(-0.5 * v, 0, 0), Vec3::Zero(), 1.0, 1.0, false, 1);
  Simulation sim(q, PeriodicBox{20.0, 20.0}, p, 0.0);
  const double initial = 0.25 * v * v;  // 2 x m v^2 / 8 with m = 1
  double deepest_elastic = 0.0;
  for (int s = 0; s < 3000; ++s) {
    sim.step();
    const Energies e = sim.energies();
    // Independent: the spring's k_n delta^2 / 2 from the positions.
    const Particles& r = sim.particles();
    const double delta = 1.0 - std::abs(r.position[1].x() - r.position[0].x());
    const double spring = delta > 0.0 ? 0.5 * c.k_n * delta * delta : 0.0;
    ASSERT_NEAR(e.elastic, spring, 1e-12 + 1e-9 * spring) << "step " << s;
    ASSERT_NEAR(e.kinetic_translational + e.elastic, initial, 1e-4 * initial) << "step " << s;
    deepest_elastic = std::max(deepest_elastic, e.elastic);
  }
  EXPECT_GT(deepest_elastic, 0.99 * initial);  // the collision happened and reached its turning point
}

TEST(LinearLaw, TangentialSpringIsLinearThenSlidesAtTheCoulombLimit) {
  ContactParameters c = linear_contact();
  c.gamma_t = 0.0;
  const LinearLaw law{c};
  const double dt = 1.0e-4, overlap = 0.002, v_t = 0.5;
  const Vec3 n(0.0, 0.0, 1.0), t(1.0, 0.0, 0.0);
  const testing::ContactGeometry g{n, overlap, 1.0, 0.5, v_t * t};
  const double f_n = c.k_n * overlap;  // no factor sqrt(delta d): the linear law
  const double u_slip = c.mu * f_n / c.k_t;
  Vec3 u = Vec3::Zero();
  for (int k = 1; k <= 400; ++k) {
    const testing::ContactForce f = testing::evaluate(law, g, u, dt);
    ASSERT_NEAR(f.normal_force, f_n, 1e-12 * f_n);
    const double u_free = v_t * k * dt;
    if (u_free < 0.999 * u_slip) {
      ASSERT_NEAR(f.tangential_force.x(), -c.k_t * u_free, 1e-9 * f_n) << "step " << k;
    } else if (u_free > 1.001 * u_slip) {
      ASSERT_NEAR(f.tangential_force.x(), -c.mu * f_n, 1e-9 * f_n) << "step " << k;
      ASSERT_NEAR(u.x(), u_slip, 1e-12) << "step " << k;  // the spring holds what friction can
    }
    ASSERT_NEAR(f.elastic_energy, 0.5 * c.k_n * overlap * overlap + 0.5 * c.k_t * u.squaredNorm(),
                1e-12 * f_n);
  }
}

// A sphere dropped onto a fixed one with spin and sideways velocity: the
// final spin and sideways velocity, and the largest history length seen.
struct Bounce {
  Vec3 velocity, spin;
  bool kept_history;
};
Bounce bounce(ContactLaw law, double mu, double v_t, const Vec3& spin) {
  EngineParameters p;
  p.contact.law = law;
  p.contact.mu = mu;
  p.gravity = 0.0;
  Particles q;
  q.add(Vec3(5.0, 5.0, 5.0), Vec3::Zero(), Vec3::Zero(), 1.0, 1.0, true, 0);
  q.add(Vec3(5.0, 5.0, 6.02), Vec3(v_t, 0.0, -1.0), spin, 1.0, 1.0, false, 1);
  Simulation sim(q, PeriodicBox{20.0, 20.0}, p, 0.0);
  Bounce out{Vec3::Zero(), Vec3::Zero(), sim.neighbour_list().keeps_history()};
  bool touched = false;
  while (sim.step_count() < 100'000) {
    sim.step();
    if (!sim.neighbour_list().tangential_displacement.empty() || !sim.contacts().empty())
      out.kept_history = true;
    if (sim.last_contacts().contact_count > 0)
      touched = true;
    else if (touched)
      break;
  }
  EXPECT_TRUE(touched);
  const Particles& r = sim.particles();
  const std::size_t mobile = r.is_fixed(0) ? 1 : 0;
  out.velocity = r.velocity[mobile];
  out.spin = r.angular_velocity[mobile];
  return out;
}

TEST(Frictionless, KeepsNoHistoryAndDoesNoTangentialWork) {
  const Vec3 spin(0.3, -2.0, 0.7);
  for (ContactLaw law : {ContactLaw::hertz, ContactLaw::linear}) {
    // Spinning, falling straight down: the normal stays vertical, so without
    // friction nothing may change the spin or start a sideways motion, exactly.
    const Bounce frictionless = bounce(law, 0.0, 0.0, spin);
    EXPECT_FALSE(frictionless.kept_history) << to_string(law);
    EXPECT_EQ(frictionless.spin, spin) << to_string(law);
    EXPECT_EQ(frictionless.velocity.x(), 0.0) << to_string(law);
    EXPECT_EQ(frictionless.velocity.y(), 0.0) << to_string(law);
    EXPECT_GT(frictionless.velocity.z(), 0.5) << to_string(law);  // bounced
    // The same with friction: the spin is braked and the sphere is thrown sideways.
    const Bounce frictional = bounce(law, 0.5, 0.0, spin);
    EXPECT_TRUE(frictional.kept_history) << to_string(law);
    EXPECT_LT(frictional.spin.norm(), 0.9 * spin.norm()) << to_string(law);
    EXPECT_GT(std::hypot(frictional.velocity.x(), frictional.velocity.y()), 0.01) << to_string(law);
    // Sliding sideways: only the normal's small tilt during the contact acts
    // on v_x without friction; with friction the sliding is braked.
    const double v_t = 0.4;
    EXPECT_NEAR(bounce(law, 0.0, v_t, Vec3::Zero()).velocity.x(), v_t, 0.03) << to_string(law);
    EXPECT_LT(bounce(law, 0.5, v_t, Vec3::Zero()).velocity.x(), v_t - 0.05) << to_string(law);
  }
}

TEST(LinearLaw, TimeStepLimitAndOverlapFollowTheOscillator) {
  const ContactParameters c = linear_contact();
  // Undamped, Verlet's limit is 2 / omega with omega^2 = k_n / m_eff, the
  // lightest pair (two unit spheres) and any speed.
  ContactParameters undamped = c;
  undamped.gamma_n = 0.0;
  const double m = sphere_mass(1.0);
  ASSERT_EQ(m, 1.0);  // the unit of mass is the sphere's
  const double m_eff = 0.5 * m;
  EXPECT_NEAR(stable_time_step(undamped, 1.0, 10.0), 2.0 / std::sqrt(c.k_n / m_eff), 1e-15);
  EXPECT_EQ(stable_time_step(undamped, 1.0, 1.0), stable_time_step(undamped, 1.0, 10.0));
  // The deepest overlap against the base: v sqrt(m / k_n).
  EXPECT_NEAR(deepest_overlap_fraction(c, 1.0, 10.0), 10.0 * std::sqrt(m / c.k_n), 1e-15);
  EXPECT_NEAR(collision_time(c, 1.0, 3.0), std::numbers::pi * std::sqrt(m_eff / c.k_n), 1e-15);
  // The paper's dt is well inside the limit; a step at the limit is refused naming the field.
  EngineParameters p;
  p.contact = c;
  EXPECT_NO_THROW(validate(p, 1.0));
  p.time_step = stable_time_step(c, 1.0, p.max_impact_speed);
  try {
    validate(p, 1.0);
    ADD_FAILURE() << "a time step at the stability limit was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "time_step");
    EXPECT_NE(std::string(e.what()).find("linear law"), std::string::npos) << e.what();
  }
}

TEST(LinearLaw, NamesParseAndUnknownOnesAreRefused) {
  EXPECT_EQ(parse_contact_law("hertz"), ContactLaw::hertz);
  EXPECT_EQ(parse_contact_law("linear"), ContactLaw::linear);
  EXPECT_EQ(to_string(ContactLaw::linear), "linear");
  try {
    parse_contact_law("hooke");
    ADD_FAILURE() << "an unknown law was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "law");
    EXPECT_NE(std::string(e.what()).find("'hooke'"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace chute
