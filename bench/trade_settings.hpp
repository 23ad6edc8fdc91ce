#pragma once
// The settings the speed-for-accuracy study measures: the paper's contact
// law at larger time steps, and softer contacts at larger steps still.
//
// A softer contact keeps the paper's restitution (chute::softened_contact).
#include <cmath>
#include <string>
#include <vector>

#include "chute/accuracy.hpp"
#include "chute/parameters.hpp"

namespace chute::bench {

struct TradeSetting {
  std::string name;
  double k_n;        // [m g / d]
  double time_step;  // [tau]
  double skin;       // [d]: pure speed (the forces do not depend on it)
  // The fastest impact the setting must take (EngineParameters): a softer
  // contact at the paper's 10 sqrt(g d) would overlap beyond 0.1 d, which
  // the engine refuses; 5 is above any impact of the standard chute.
  double max_impact_speed = 10.0;
  // The setting whose scene pours the base and the pile (empty: its own).
  // A scene's preparation step follows its max_impact_speed, and a slab base
  // is poured, so a setting that lowers it would run on another base: the
  // steps past 2.85e-3 tau start from the base and pile of dt2.5e-3.
  std::string pile_from;
};

// The fastest impact at which the engine accepts the paper's law at step
// `time_step` (validate: at most half the Verlet limit of that impact's
// stiffness), rounded down to two digits. Past 2.85e-3 tau a step is
// accepted only for impacts slower than the paper's 10 sqrt(g d): a setting
// there says how slow it assumes every impact to be, and the study measures
// what that assumption costs (collisions faster than it are still run).
inline double fastest_accepted_impact(double time_step) {
  const ContactParameters paper = EngineParameters{}.contact;
  double slow = 1e-3, fast = 10.0;
  if (largest_time_step(paper, 1.0, fast) >= time_step) return fast;
  for (int i = 0; i < 60; ++i) {
    const double mid = std::sqrt(slow * fast);
    (largest_time_step(paper, 1.0, mid) >= time_step ? slow : fast) = mid;
  }
  const double unit = std::pow(10.0, std::floor(std::log10(slow)) - 1.0);
  return std::floor(slow / unit) * unit;
}

inline EngineParameters parameters_of(const TradeSetting& s) {
  EngineParameters p;  // the paper's
  p.contact = softened_contact(p.contact, s.k_n);
  p.time_step = s.time_step;
  p.skin = s.skin;
  p.max_impact_speed = s.max_impact_speed;
  return p;
}

// Candidates, not presets: the presets are chosen from what these measure.
inline std::vector<TradeSetting> trade_settings() {
  return {
      {"paper", 2.0e5, 1.0e-4, 0.05, 10.0, ""},    //
      {"dt2e-4", 2.0e5, 2.0e-4, 0.08, 10.0, ""},   //
      {"dt5e-4", 2.0e5, 5.0e-4, 0.15, 10.0, ""},   //
      {"dt1e-3", 2.0e5, 1.0e-3, 0.25, 10.0, ""},   //
      {"dt2e-3", 2.0e5, 2.0e-3, 0.35, 10.0, ""},   //
      {"dt2.5e-3", 2.0e5, 2.5e-3, 0.4, 10.0, ""},  //
      // Past the step the engine accepts for impacts at 10 sqrt(g d), up to
      // the Verlet limit of such an impact (5.7e-3 tau) and beyond it.
      {"dt3e-3", 2.0e5, 3.0e-3, 0.45, fastest_accepted_impact(3.0e-3), "dt2.5e-3"},  //
      {"dt4e-3", 2.0e5, 4.0e-3, 0.5, fastest_accepted_impact(4.0e-3), "dt2.5e-3"},   //
      {"dt5e-3", 2.0e5, 5.0e-3, 0.55, fastest_accepted_impact(5.0e-3), "dt2.5e-3"},  //
      {"dt6e-3", 2.0e5, 6.0e-3, 0.6, fastest_accepted_impact(6.0e-3), "dt2.5e-3"},   //
      {"kn2e4-dt1e-3", 2.0e4, 1.0e-3, 0.25, 5.0, ""},                                //
      {"kn2e4-dt2e-3", 2.0e4, 2.0e-3, 0.35, 5.0, ""},                                //
  };
}

}  // namespace chute::bench
