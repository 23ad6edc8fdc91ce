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

struct HertzianContact {
  ContactParameters p;

  // `tangential_displacement` is the pair's history u_t; it is updated here.
  [[gnu::always_inline]] inline ContactForce evaluate(const ContactGeometry& g, Vec3& tangential_displacement,
                                                      double dt) const {
    const Vec3& n = g.normal;
    const double hertz = std::sqrt(g.overlap * g.effective_diameter);
    const double v_n_scalar = g.relative_velocity.dot(n);
    const Vec3 v_t = g.relative_velocity - v_n_scalar * n;

    const double normal_force = hertz * (p.k_n * g.overlap - g.effective_mass * p.gamma_n * v_n_scalar);

    Vec3& u_t = tangential_displacement;
    u_t -= u_t.dot(n) * n;
    u_t += v_t * dt;

    Vec3 tangential_force = -hertz * (p.k_t * u_t + g.effective_mass * p.gamma_t * v_t);
    const double coulomb_limit = p.mu * std::abs(normal_force);
    const double f_t2 = tangential_force.squaredNorm();
    if (f_t2 > coulomb_limit * coulomb_limit) {
      tangential_force *= coulomb_limit / std::sqrt(f_t2);
      // u_t that reproduces the truncated force: F_t = -hertz (k_t u_t + m gamma_t v_t)
      u_t = p.k_t > 0.0 ? Vec3(-(tangential_force / hertz + g.effective_mass * p.gamma_t * v_t) / p.k_t)
                        : Vec3::Zero();
    }
    return {normal_force * n + tangential_force, tangential_force, normal_force};
  }
};

}  // namespace chute
