// Accuracy presets and the softened contact law they use.
//
// softened_contact claims, from the damped Hertz law's scaling (accuracy.hpp),
// that gamma_n ~ k_n^{3/5} keeps the restitution at every impact speed and
// that the collision time then scales exactly as k_n^{-2/5}. Both are checked
// here against head-on collisions integrated finely by the engine itself.
#include <gtest/gtest.h>

#include <cmath>

#include "chute/accuracy.hpp"
#include "chute/errors.hpp"
#include "chute/simulation.hpp"
#include "head_on.hpp"

namespace chute {
namespace {

// Two unit spheres meet head-on at relative speed v with
// `steps_per_collision` steps per undamped Hertz collision time.
testing::HeadOn bounce(const ContactParameters& contact, double v, double steps_per_collision) {
  EngineParameters p;
  p.contact = contact;
  p.time_step = collision_time(contact, 1.0, v) / steps_per_collision;
  p.max_overlap_fraction = 0.5;
  p.max_impact_speed = 1.0;  // the softest contact here must pass validation; v <= 3 is checked below
  return testing::head_on_collision(p, v);
}

TEST(SoftenedContact, KeepsTheRestitutionAndScalesTheCollisionTimeAsKnToTheMinusTwoFifths) {
  const ContactParameters paper;
  for (const double v : {0.1, 1.0, 3.0}) {
    const testing::HeadOn reference = bounce(paper, v, 2000.0);
    for (const double k_n : {2.0e4, 2.0e3, 2.0e6}) {
      const ContactParameters soft = softened_contact(paper, k_n);
      EXPECT_DOUBLE_EQ(soft.k_t / soft.k_n, paper.k_t / paper.k_n);
      EXPECT_DOUBLE_EQ(soft.gamma_t / soft.gamma_n, paper.gamma_t / paper.gamma_n);
      EXPECT_EQ(soft.mu, paper.mu);
      const testing::HeadOn b = bounce(soft, v, 2000.0);
      // 2000 steps per collision: the integration error is ~1e-5 in e.
      EXPECT_NEAR(b.restitution, reference.restitution, 5e-5) << "k_n = " << k_n << ", v = " << v;
      EXPECT_NEAR(b.duration / reference.duration, std::pow(k_n / paper.k_n, -0.4), 1e-4)
          << "k_n = " << k_n << ", v = " << v;
    }
    // The damping alone, unscaled, would change it: the check can fail.
    ContactParameters unscaled = paper;
    unscaled.k_n = 2.0e4;
    unscaled.k_t = 2.0 / 7.0 * 2.0e4;
    EXPECT_GT(std::abs(bounce(unscaled, v, 2000.0).restitution - reference.restitution), 1e-3);
  }
}

TEST(Accuracy, PresetsAreNamedAndPaperIsTheSeedsSetting) {
  for (const Accuracy a : {Accuracy::paper, Accuracy::balanced, Accuracy::fast})
    EXPECT_EQ(parse_accuracy(to_string(a)), a);
  try {
    parse_accuracy("quick");
    FAIL() << "accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "accuracy");
    EXPECT_NE(std::string(e.what()).find("'quick'"), std::string::npos);
  }
  const EngineParameters seed;
  const EngineParameters paper = with_accuracy(seed, Accuracy::paper);
  EXPECT_EQ(paper.time_step, seed.time_step);
  EXPECT_EQ(paper.skin, seed.skin);
  EXPECT_EQ(paper.contact.k_n, seed.contact.k_n);
  EXPECT_EQ(paper.contact.k_t, seed.contact.k_t);
  EXPECT_EQ(paper.contact.gamma_n, seed.contact.gamma_n);
  EXPECT_EQ(paper.contact.gamma_t, seed.contact.gamma_t);
  // A preset keeps what it does not set.
  EngineParameters custom;
  custom.contact.mu = 0.3;
  custom.gravity = 0.5;
  const EngineParameters fast = with_accuracy(custom, Accuracy::fast);
  EXPECT_EQ(fast.contact.mu, 0.3);
  EXPECT_EQ(fast.gravity, 0.5);
  // Each preset is integrable: inside the stability limit it is checked against.
  for (const Accuracy a : {Accuracy::balanced, Accuracy::fast}) {
    const EngineParameters p = with_accuracy({}, a);
    EXPECT_NO_THROW(validate(p, 1.0)) << to_string(a);
    EXPECT_GT(p.time_step, seed.time_step) << to_string(a);
  }
}

}  // namespace
}  // namespace chute
