#pragma once
// Named trades of accuracy for speed: the contact stiffness, the time step
// and the neighbour skin of a run. `paper` is the seed's setting; the others
// were chosen from the measurements in docs/speed-accuracy.md (made by
// bench/trade_study.cpp), which give each one's speed-up and deviations.
#include <string>

#include "chute/parameters.hpp"

namespace chute {

enum class Accuracy { paper, balanced, fast };

// "paper", "balanced" or "fast"; anything else is an InputError naming `accuracy`.
Accuracy parse_accuracy(const std::string& name);
std::string to_string(Accuracy accuracy);

// The paper's contact law made softer or stiffer without changing its
// restitution: for the damped Hertz law, scaled by a collision's own length
// delta_0 = (m v^2 / k_n)^{2/5} and time delta_0 / v, the one parameter left
// is gamma_n (m / k_n)^{3/5} v^{1/5}. So gamma_n scaled as k_n^{3/5} keeps
// e_n at every impact speed, and only the softness changes (overlaps and
// collision times, both as k_n^{-2/5}). For the linear law e_n depends on
// gamma_n sqrt(m / k_n) alone, so gamma_n scales as k_n^{1/2}. k_t = 2/7 k_n
// and gamma_t = gamma_n / 2 follow as in the paper. `paper` is the law to
// scale (its mu and its law are kept).
ContactParameters softened_contact(const ContactParameters& paper, double k_n);

// `base` with the preset's contact stiffness (softened_contact), time step
// and skin; every other field of `base` is kept, the contact law and mu
// among them. The presets were measured with the Hertzian law
// (docs/speed-accuracy.md); the time-step limit still applies to each law.
EngineParameters with_accuracy(EngineParameters base, Accuracy accuracy);

}  // namespace chute
