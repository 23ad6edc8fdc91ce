#pragma once
// Everything the integration reads besides the particles: the contact law's
// constants, the time step and the engine's safety limits. Defaults are the
// seed paper's (units d = m = g = 1).
#include "chute/contact_law.hpp"

namespace chute {

struct EngineParameters {
  ContactParameters contact;
  double time_step = 1.0e-4;  // dt [tau]
  double gravity = 1.0;       // |g| [g]; 0 switches gravity off (tests of conservation laws)
  double skin = 0.05;         // Verlet skin [d] (BENCHMARKS.md has the measurement)
  // The integration stops with an error when an overlap exceeds this
  // fraction of the smaller diameter: far beyond any overlap the paper's
  // stiffness produces, so reaching it means the step or the input is wrong.
  double max_overlap_fraction = 0.1;
  // The largest normal approach speed a contact is expected to see [sqrt(g d)];
  // it sets the deepest overlap and so the stiffest contact for the time-step limit.
  double max_impact_speed = 10.0;
};

// Time step above which velocity-Verlet is unstable for the stiffest contact
// expected: two of the lightest particles meeting at max_impact_speed.
// Hertz gives the deepest overlap delta_max from (2/5) k_n sqrt(d_eff)
// delta_max^{5/2} = m_eff v^2 / 2; linearised there the contact is a damped
// oscillator with omega^2 = (3/2) k_n sqrt(d_eff delta_max)/m_eff and damping
// rate c = gamma_n sqrt(d_eff delta_max). The linear law is that oscillator
// at any overlap, omega^2 = k_n / m_eff and c = gamma_n. Verlet is stable for
// dt < (2/omega) (sqrt(1 + zeta^2) - zeta), zeta = c / (2 omega).
double stable_time_step(const ContactParameters& contact, double min_diameter, double max_impact_speed);

// The largest time step validate() accepts: half the stability limit. At the
// limit itself a collision at max_impact_speed is integrated in ~2 steps and
// gains energy (e_n = 2.2 for the paper's law, 1.7 at k_n = 2e8:
// tests/test_extremes.cpp); at half of it (~4 steps per collision) e_n is
// within 2.5 % of the resolved collision and below 1 for k_n from 2e3 to 2e8.
double largest_time_step(const ContactParameters& contact, double min_diameter, double max_impact_speed);

// The deepest overlap of a sphere of diameter d meeting a fixed one at
// `impact_speed` under the undamped law (damping only makes it shallower),
// relative to d: Hertz (5 m v^2 / (4 k_n sqrt(d)))^{2/5} / d, linear
// v sqrt(m / k_n) / d.
double deepest_overlap_fraction(const ContactParameters& contact, double diameter, double impact_speed);

// Duration of a head-on collision at speed v of two spheres of diameter d
// under the undamped law: Hertz t_c = 3.2181 (m_eff^2 / (K^2 v))^{1/5} with
// K = k_n sqrt(d_eff); linear pi sqrt(m_eff / k_n) at any speed. Used to
// report how many steps resolve a collision.
double collision_time(const ContactParameters& contact, double diameter, double impact_speed);

// Refuses values outside what the engine can integrate (InputError names the
// field): among them a time step above largest_time_step, and a contact so
// soft that an impact at max_impact_speed would overlap by more than
// max_overlap_fraction (the run would stop there).
void validate(const EngineParameters& p, double min_diameter);

}  // namespace chute
