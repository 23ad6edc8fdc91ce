#pragma once
// The contact laws. Both are spring-dashpots with static friction whose
// stiffness and damping grow with the overlap delta as a factor f(delta):
//
//   F_n = f(delta) ( k_n delta n   - m_eff gamma_n v_n )
//   F_t = f(delta) ( -k_t u_t      - m_eff gamma_t v_t ),  |F_t| <= mu |F_n|
//
// in units d = m = g = 1.
// * hertz, the seed paper's eqs. (3)-(4): f = sqrt(delta/d), taken for
//   unequal spheres as sqrt(delta d_eff) with d_eff = 2 d_i d_j / (d_i + d_j)
//   (d_eff = d = 1 for the monodisperse case), which is Hertz's sqrt(R_eff)
//   scaling and the same as LAMMPS' gran/hertz/history with k_n^LAMMPS = 2 k_n.
// * linear, the other model of Silbert et al. (2001): f = 1, LAMMPS'
//   gran/hooke/history with the same k_n and gamma_n. A head-on collision is
//   a damped oscillator, m_eff x'' + m_eff gamma_n x' + k_n x = 0: it lasts
//   pi / sqrt(k_n / m_eff - gamma_n^2 / 4) and e_n = exp(-gamma_n t_c / 2)
//   at any speed.
//
// Open choices (docs/physics.md has the reasoning):
// * The Coulomb test uses the magnitude of the full normal force, damping
//   included, as LAMMPS does.
// * u_t is carried into the current tangent plane by removing its normal
//   component (as LAMMPS does), then advanced by v_t dt. The length this
//   loses is second order in the normal's rotation per step, ~(w dt)^2 / 2
//   ~ 1e-9 of |u_t| per step in a flow at the paper's dt.
// * When the Coulomb limit truncates F_t, u_t is reset to the displacement
//   that gives the truncated force, so that the spring stores no more than
//   what the friction can hold.
// * A frictionless contact (mu = 0) has no tangential force whatever u_t
//   is, so its law keeps no history and computes no tangential part.
#include <cmath>
#include <cstdint>
#include <string>

namespace chute {

// Eight bytes, as the doubles beside it: ContactParameters has no padding,
// so that its bytes say everything (checkpoint tests compare them).
enum class ContactLaw : std::uint64_t { hertz, linear };

// The law's name in scene files, checkpoints and reports: "hertz", "linear".
std::string to_string(ContactLaw law);
// The inverse; InputError naming `contact.law` for any other name.
ContactLaw parse_contact_law(const std::string& name);

struct ContactParameters {
  double k_n = 2.0e5;              // normal stiffness [m g / d]
  double k_t = 2.0 / 7.0 * 2.0e5;  // tangential stiffness
  double gamma_n = 50.0;           // normal damping [sqrt(g/d)]
  double gamma_t = 25.0;           // tangential damping
  double mu = 0.5;                 // Coulomb friction coefficient
  ContactLaw law = ContactLaw::hertz;
};

// What a law reads of one contact, in plain doubles (x, y, z components).
struct ContactKinematics {
  double normal[3];             // n = (r_i - r_j)/|r_i - r_j|
  double overlap;               // delta >= 0
  double effective_diameter;    // d_eff
  double effective_mass;        // m_eff
  double relative_velocity[3];  // of i's surface relative to j's at the contact point
};

// What one evaluation returns.
struct LawOutput {
  double force[3];        // F_n + F_t on i; j receives the opposite
  double tangential[3];   // F_t alone, for the torques
  double normal_force;    // signed normal component (positive repulsive)
  double elastic_energy;  // stored in the springs after the evaluation [m g d]
};

// How the stiffness grows with the overlap, and the normal spring's energy
// integral of k_n f(delta) delta d(delta) = k_n f(delta) delta^2 * coefficient.
struct HertzScaling {
  static constexpr ContactLaw law = ContactLaw::hertz;
  static constexpr double normal_energy_coefficient = 0.4;
  [[gnu::always_inline]] static double factor(double overlap, double effective_diameter) {
    return std::sqrt(overlap * effective_diameter);
  }
};
struct LinearScaling {
  static constexpr ContactLaw law = ContactLaw::linear;
  static constexpr double normal_energy_coefficient = 0.5;
  [[gnu::always_inline]] static double factor(double, double) { return 1.0; }
};

// A law as a value: its parameters and one evaluation, in plain doubles and
// without branches (the Coulomb truncation is a selection), so that a loop
// over contacts vectorises. `u` is the pair's history u_t, updated in place
// (untouched, and unused, when the law has none).
template <class Scaling, bool Frictional>
struct SpringDashpotLaw {
  static constexpr bool has_history = Frictional;
  ContactParameters p;

  [[gnu::always_inline]] LawOutput evaluate(const ContactKinematics& c, double u[3], double dt) const {
    const double* n = c.normal;
    const double* v = c.relative_velocity;
    const double f = Scaling::factor(c.overlap, c.effective_diameter);
    const double v_n = v[0] * n[0] + v[1] * n[1] + v[2] * n[2];
    LawOutput out;
    out.normal_force = f * (p.k_n * c.overlap - c.effective_mass * p.gamma_n * v_n);
    if constexpr (!Frictional) {
      for (int a = 0; a < 3; ++a) {
        out.tangential[a] = 0.0;
        out.force[a] = out.normal_force * n[a];
      }
      out.elastic_energy = elastic_energy(c.overlap, c.effective_diameter, u);
      return out;
    } else {
      const double damping_t = c.effective_mass * p.gamma_t;
      const double u_n = u[0] * n[0] + u[1] * n[1] + u[2] * n[2];
      double v_t[3];
      double f_t2 = 0.0;
      for (int a = 0; a < 3; ++a) {
        v_t[a] = v[a] - v_n * n[a];
        u[a] = (u[a] - u_n * n[a]) + v_t[a] * dt;
        out.tangential[a] = -f * (p.k_t * u[a] + damping_t * v_t[a]);
        f_t2 += out.tangential[a] * out.tangential[a];
      }
      const double coulomb_limit = p.mu * std::abs(out.normal_force);
      const bool slips = f_t2 > coulomb_limit * coulomb_limit;
      // Both outcomes are computed and one is selected (the other may be
      // inf or NaN, unused): branches would keep the loop over contacts scalar.
      const double truncation = coulomb_limit / std::sqrt(f_t2);
      const double scale = slips ? truncation : 1.0;
      // When slipping, u_t becomes the displacement that reproduces the
      // truncated force s F_t = -f (k_t u_t + m gamma_t v_t):
      // u_t = s u + (s - 1) (m gamma_t / k_t) v_t, with no division per contact.
      const double slip_damping = (scale - 1.0) * (c.effective_mass * (p.gamma_t / p.k_t));
      for (int a = 0; a < 3; ++a) {
        out.tangential[a] *= scale;
        const double u_slipping = scale * u[a] + slip_damping * v_t[a];
        u[a] = slips ? (p.k_t > 0.0 ? u_slipping : 0.0) : u[a];
        out.force[a] = out.normal_force * n[a] + out.tangential[a];
      }
      out.elastic_energy = elastic_energy(c.overlap, c.effective_diameter, u);
      return out;
    }
  }

  // The energy in the springs of a contact at `overlap` with history `u`
  // (ignored without friction): the normal spring's integral, and the
  // tangential spring's energy at the current overlap (its stiffness depends
  // on delta, so this is the usual approximation, not a potential).
  [[gnu::always_inline]] double elastic_energy(double overlap, double effective_diameter,
                                               const double u[3]) const {
    const double f = Scaling::factor(overlap, effective_diameter);
    const double normal = Scaling::normal_energy_coefficient * p.k_n * f * overlap * overlap;
    if constexpr (Frictional)
      return normal + 0.5 * p.k_t * f * (u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
    else
      return normal;
  }
};

using HertzianLaw = SpringDashpotLaw<HertzScaling, true>;
using FrictionlessHertzianLaw = SpringDashpotLaw<HertzScaling, false>;
using LinearLaw = SpringDashpotLaw<LinearScaling, true>;
using FrictionlessLinearLaw = SpringDashpotLaw<LinearScaling, false>;

// Whether a scene's contacts keep a tangential history.
inline bool has_friction(const ContactParameters& p) { return p.mu > 0.0; }

// Calls f(law) with the law type that `p` selects (a frictionless variant
// when mu = 0), so that the caller is compiled once per law.
template <class F>
decltype(auto) with_law(const ContactParameters& p, F&& f) {
  const bool frictional = has_friction(p);
  switch (p.law) {
    case ContactLaw::linear:
      return frictional ? f(LinearLaw{p}) : f(FrictionlessLinearLaw{p});
    case ContactLaw::hertz:
      break;
  }
  return frictional ? f(HertzianLaw{p}) : f(FrictionlessHertzianLaw{p});
}

}  // namespace chute
