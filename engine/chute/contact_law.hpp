#pragma once
// The contact law of Silbert, Landry and Grest, eqs. (3)-(4):
//
//   F_n = sqrt(delta/d) ( k_n delta n        - m_eff gamma_n v_n )
//   F_t = sqrt(delta/d) ( -k_t u_t           - m_eff gamma_t v_t ),  |F_t| <= mu |F_n|
//
// in units d = m = g = 1. For unequal spheres the factor sqrt(delta/d) is
// taken as sqrt(delta d_eff) with d_eff = 2 d_i d_j / (d_i + d_j) (so that
// d_eff = d = 1 for the monodisperse case), which is Hertz's sqrt(R_eff)
// scaling and the same as LAMMPS' gran/hertz/history with k_n^LAMMPS = 2 k_n.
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
#include <cmath>

#include "chute/vec3.hpp"

namespace chute {

struct ContactParameters {
  double k_n = 2.0e5;              // normal stiffness [m g / d]
  double k_t = 2.0 / 7.0 * 2.0e5;  // tangential stiffness
  double gamma_n = 50.0;           // normal damping [sqrt(g/d)]
  double gamma_t = 25.0;           // tangential damping
  double mu = 0.5;                 // Coulomb friction coefficient
};

// Geometry and kinematics of one contact, read-only to the law.
struct ContactGeometry {
  Vec3 normal;                // n = (r_i - r_j)/|r_i - r_j|
  double overlap;             // delta > 0
  double effective_diameter;  // d_eff
  double effective_mass;      // m_eff
  Vec3 relative_velocity;     // of i's surface relative to j's at the contact point
};

struct ContactForce {
  Vec3 force_on_i;        // F_n + F_t; j receives the opposite
  Vec3 tangential_force;  // F_t alone, for the torques
  double normal_force;    // signed normal component of F_n (positive repulsive)
};

struct LawOutput {
  double force[3];       // F_n + F_t on i
  double tangential[3];  // F_t
  double normal_force;   // signed normal component (positive repulsive)
};

// The law for one contact in plain doubles and without branches (the
// Coulomb truncation is a selection), so that a loop over contacts
// vectorises. Arrays are the x, y, z components. `u` is the history u_t,
// updated in place.
[[gnu::always_inline]] inline LawOutput hertz_law(const ContactParameters& p, double dt, const double n[3],
                                                  double overlap, double effective_diameter,
                                                  double effective_mass, const double v[3], double u[3]) {
  const double hertz = std::sqrt(overlap * effective_diameter);
  const double v_n = v[0] * n[0] + v[1] * n[1] + v[2] * n[2];
  const double damping_t = effective_mass * p.gamma_t;
  LawOutput out;
  out.normal_force = hertz * (p.k_n * overlap - effective_mass * p.gamma_n * v_n);

  const double u_n = u[0] * n[0] + u[1] * n[1] + u[2] * n[2];
  double v_t[3];
  double f_t2 = 0.0;
  for (int a = 0; a < 3; ++a) {
    v_t[a] = v[a] - v_n * n[a];
    u[a] = (u[a] - u_n * n[a]) + v_t[a] * dt;
    out.tangential[a] = -hertz * (p.k_t * u[a] + damping_t * v_t[a]);
    f_t2 += out.tangential[a] * out.tangential[a];
  }
  const double coulomb_limit = p.mu * std::abs(out.normal_force);
  const bool slips = f_t2 > coulomb_limit * coulomb_limit;
  // Both outcomes are computed and one is selected (the other may be inf or
  // NaN, unused): branches would keep the loop over contacts scalar.
  const double truncation = coulomb_limit / std::sqrt(f_t2);
  const double scale = slips ? truncation : 1.0;
  // When slipping, u_t becomes the displacement that reproduces the
  // truncated force s F_t = -hertz (k_t u_t + m gamma_t v_t):
  // u_t = s u + (s - 1) (m gamma_t / k_t) v_t, with no division per contact.
  const double slip_damping = (scale - 1.0) * (effective_mass * (p.gamma_t / p.k_t));
  for (int a = 0; a < 3; ++a) {
    out.tangential[a] *= scale;
    const double u_slipping = scale * u[a] + slip_damping * v_t[a];
    u[a] = slips ? (p.k_t > 0.0 ? u_slipping : 0.0) : u[a];
    out.force[a] = out.normal_force * n[a] + out.tangential[a];
  }
  return out;
}

struct HertzianContact {
  ContactParameters p;

  // `tangential_displacement` is the pair's history u_t; it is updated here.
  ContactForce evaluate(const ContactGeometry& g, Vec3& tangential_displacement, double dt) const {
    const LawOutput out = hertz_law(p, dt, g.normal.data(), g.overlap, g.effective_diameter, g.effective_mass,
                                    g.relative_velocity.data(), tangential_displacement.data());
    return {Vec3(out.force[0], out.force[1], out.force[2]),
            Vec3(out.tangential[0], out.tangential[1], out.tangential[2]), out.normal_force};
  }
};

}  // namespace chute
