#include "chute/accuracy.hpp"

#include <cmath>

#include "chute/errors.hpp"

namespace chute {

namespace {

struct Preset {
  Accuracy accuracy;
  const char* name;
  double k_n;        // [m g / d]
  double time_step;  // [tau]
  double skin;       // [d]
};

// docs/speed-accuracy.md has the measurements behind each row. The skin
// changes no force (the same bits for any skin), only the speed: `fast`'s
// 0.25 d is the fastest of its scans (BENCHMARKS.md, the long base 0.85
// times the wall time of 0.4 d; the standard chute and the thick flow 0.97
// and 0.99).
constexpr Preset kPresets[] = {
    {Accuracy::paper, "paper", 2.0e5, 1.0e-4, 0.05},
    {Accuracy::balanced, "balanced", 2.0e5, 1.0e-3, 0.25},
    {Accuracy::fast, "fast", 2.0e5, 2.5e-3, 0.25},
};

const Preset& preset(Accuracy a) {
  for (const Preset& p : kPresets)
    if (p.accuracy == a) return p;
  throw InputError("accuracy", "unknown preset " + std::to_string(static_cast<int>(a)));
}

}  // namespace

Accuracy parse_accuracy(const std::string& name) {
  for (const Preset& p : kPresets)
    if (name == p.name) return p.accuracy;
  throw InputError("accuracy", "unknown preset '" + name + "' (expected paper, balanced or fast)");
}

std::string to_string(Accuracy accuracy) { return preset(accuracy).name; }

ContactParameters softened_contact(const ContactParameters& paper, double k_n) {
  const double scale = k_n / paper.k_n;
  const double damping = std::pow(scale, paper.law == ContactLaw::linear ? 0.5 : 0.6);
  ContactParameters c = paper;
  c.k_n = k_n;
  c.k_t = paper.k_t * scale;
  c.gamma_n = paper.gamma_n * damping;
  c.gamma_t = paper.gamma_t * damping;
  return c;
}

EngineParameters with_accuracy(EngineParameters base, Accuracy accuracy) {
  const Preset& p = preset(accuracy);
  base.contact = softened_contact(ContactParameters{.mu = base.contact.mu, .law = base.contact.law}, p.k_n);
  base.time_step = p.time_step;
  base.skin = p.skin;
  return base;
}

}  // namespace chute
