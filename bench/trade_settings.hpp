#pragma once
// The settings the speed-for-accuracy study measures: the paper's contact
// law at larger time steps, and softer contacts at larger steps still.
//
// A softer contact keeps the paper's restitution (chute::softened_contact).
#include <string>
#include <vector>

#include "chute/accuracy.hpp"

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
};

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
      {"paper", 2.0e5, 1.0e-4, 0.05},              //
      {"dt2e-4", 2.0e5, 2.0e-4, 0.08},             //
      {"dt5e-4", 2.0e5, 5.0e-4, 0.15},             //
      {"dt1e-3", 2.0e5, 1.0e-3, 0.25},             //
      {"dt2e-3", 2.0e5, 2.0e-3, 0.35},             //
      {"dt2.5e-3", 2.0e5, 2.5e-3, 0.4},            //
      {"kn2e4-dt1e-3", 2.0e4, 1.0e-3, 0.25, 5.0},  //
      {"kn2e4-dt2e-3", 2.0e4, 2.0e-3, 0.35, 5.0},  //
  };
}

}  // namespace chute::bench
