#include "chute/parameters.hpp"

#include <cmath>
#include <cstdio>
#include <string>

#include "chute/errors.hpp"
#include "chute/particles.hpp"

namespace chute {

namespace {
void require(bool ok, const char* field, const std::string& reason) {
  if (!ok) throw InputError(field, reason);
}
// Deepest overlap of an undamped Hertz collision at speed v: from
// (2/5) k_n sqrt(d_eff) delta^{5/2} = m_eff v^2 / 2.
double hertz_deepest_overlap(double k_n, double m_eff, double d_eff, double v) {
  return std::pow(1.25 * m_eff * v * v / (k_n * std::sqrt(d_eff)), 0.4);
}
}  // namespace

double stable_time_step(const ContactParameters& c, double min_diameter, double max_impact_speed) {
  const double d = min_diameter;
  const double m_eff = 0.5 * sphere_mass(d);
  // The contact's stiffness at its deepest and its damping rate: Hertz's
  // grow with sqrt(d_eff delta); the linear law's are constants.
  double omega = std::sqrt(c.k_n / m_eff);
  double damping_rate = c.gamma_n;
  if (c.law == ContactLaw::hertz) {
    const double d_eff = d;
    const double delta_max = hertz_deepest_overlap(c.k_n, m_eff, d_eff, max_impact_speed);
    const double hertz = std::sqrt(d_eff * delta_max);
    omega = std::sqrt(1.5 * c.k_n * hertz / m_eff);
    damping_rate = c.gamma_n * hertz;
  }
  const double zeta = damping_rate / (2.0 * omega);
  return 2.0 / omega * (std::sqrt(1.0 + zeta * zeta) - zeta);
}

double largest_time_step(const ContactParameters& contact, double min_diameter, double max_impact_speed) {
  return 0.5 * stable_time_step(contact, min_diameter, max_impact_speed);
}

double deepest_overlap_fraction(const ContactParameters& c, double diameter, double impact_speed) {
  // Against a fixed sphere the mobile one's mass is the effective mass.
  const double m_eff = sphere_mass(diameter);
  if (c.law == ContactLaw::linear) return impact_speed * std::sqrt(m_eff / c.k_n) / diameter;
  return hertz_deepest_overlap(c.k_n, m_eff, diameter, impact_speed) / diameter;
}

double collision_time(const ContactParameters& c, double diameter, double impact_speed) {
  const double m_eff = 0.5 * sphere_mass(diameter);
  if (c.law == ContactLaw::linear) return std::acos(-1.0) * std::sqrt(m_eff / c.k_n);
  const double stiffness = c.k_n * std::sqrt(diameter);
  return 3.2181 * std::pow(m_eff * m_eff / (stiffness * stiffness * impact_speed), 0.2);
}

void validate(const EngineParameters& p, double min_diameter) {
  const ContactParameters& c = p.contact;
  require(c.k_n > 0.0 && std::isfinite(c.k_n), "k_n",
          "normal stiffness must be positive, got " + format_number(c.k_n));
  require(c.k_t >= 0.0 && std::isfinite(c.k_t), "k_t",
          "tangential stiffness must be >= 0, got " + format_number(c.k_t));
  require(c.gamma_n >= 0.0 && std::isfinite(c.gamma_n), "gamma_n",
          "damping must be >= 0, got " + format_number(c.gamma_n));
  require(c.gamma_t >= 0.0 && std::isfinite(c.gamma_t), "gamma_t",
          "damping must be >= 0, got " + format_number(c.gamma_t));
  require(c.mu >= 0.0 && std::isfinite(c.mu), "mu",
          "friction coefficient must be >= 0, got " + format_number(c.mu));
  require(p.gravity >= 0.0 && std::isfinite(p.gravity), "gravity",
          "must be >= 0, got " + format_number(p.gravity));
  require(p.skin > 0.0 && p.skin <= 1.0, "skin",
          "Verlet skin must be in (0, 1] d, got " + format_number(p.skin));
  require(p.max_overlap_fraction > 0.0 && p.max_overlap_fraction < 1.0, "max_overlap_fraction",
          "must be in (0, 1), got " + format_number(p.max_overlap_fraction));
  // Beyond ~1e3 sqrt(g d) the step limit and overlap formulas lose meaning
  // (1e308 squared is infinite) long before any chute gets there.
  require(p.max_impact_speed > 0.0 && p.max_impact_speed <= 1e3, "max_impact_speed",
          "must be in (0, 1000] sqrt(g d), got " + format_number(p.max_impact_speed));
  require(min_diameter > 0.0 && std::isfinite(min_diameter), "diameter",
          "particle diameters must be positive, got " + format_number(min_diameter));
  const double overlap = deepest_overlap_fraction(c, min_diameter, p.max_impact_speed);
  require(overlap <= p.max_overlap_fraction, "k_n",
          "k_n = " + format_number(c.k_n) + " is too soft: a sphere meeting the base at max_impact_speed " +
              format_number(p.max_impact_speed) + " would overlap it by " + format_number(overlap) +
              " of its diameter, beyond max_overlap_fraction " + format_number(p.max_overlap_fraction) +
              " (stiffen the contact, or lower max_impact_speed if no impact is that fast)");
  const double dt_max = largest_time_step(c, min_diameter, p.max_impact_speed);
  require(p.time_step > 0.0 && p.time_step <= dt_max, "time_step",
          "must be in (0, " + format_number(dt_max) +
              "], half the Verlet stability limit of the stiffest contact (" + to_string(c.law) +
              " law, k_n = " + format_number(c.k_n) + ", impact speed " + format_number(p.max_impact_speed) +
              "), got " + format_number(p.time_step));
}

}  // namespace chute
