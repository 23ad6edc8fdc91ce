#include "chute_scenefile/presets.hpp"

#include <cmath>
#include <numbers>

#include "chute_scenejson/scene_error.hpp"

namespace chute::scenefile {

namespace {

// The paper's chute A: 20 d x 10 d on the rough (slab) base at 24 deg,
// N = 6000 (h ~ 26 d) unless the user gives N. Set explicitly, so that the
// preset stays the paper's scene whatever the engine's defaults become.
v1::Scene standard() {
  v1::Scene s;
  s.set_length_x(20.0);
  s.set_length_y(10.0);
  s.set_pile_count(6000);
  s.set_tilt_deg(24.0);
  s.set_base(v1::Scene::SLAB);
  return s;
}

// Section VI's large base, A = 200 d x 10 d with h ~ 50 d: from
// h = pi N / (6 A phi) with the static phi = 0.60, N = 6 A phi h / pi.
v1::Scene large_base(double tilt_deg) {
  constexpr double kHeight = 50.0, kArea = 200.0 * 10.0, kStaticVolumeFraction = 0.60;
  v1::Scene s;
  s.set_length_x(200.0);
  s.set_length_y(10.0);
  s.set_pile_count(std::llround(kHeight * kArea * kStaticVolumeFraction / (std::numbers::pi / 6.0)));
  s.set_tilt_deg(tilt_deg);
  s.set_base(v1::Scene::SLAB);
  return s;
}

// Initiation: a static pile at 0 deg, to be tilted to 24 deg. The paper's
// fig. 5 shows profiles 0.25 tau apart, so frames are 0.25 tau long.
v1::Scene initiation() {
  v1::Scene s = large_base(0.0);
  s.mutable_profile()->set_window(2500);
  return s;
}

// Cessation: steady flow at 24 deg, to be lowered to 18 deg. The paper's
// fig. 6 shows profiles 10 tau apart.
v1::Scene cessation() {
  v1::Scene s = large_base(24.0);
  s.mutable_profile()->set_window(100000);
  return s;
}

// The standard chute on the base that came closest to the paper's flow line
// in the base study (docs/reproduction.md, "The base-roughness question"):
// glued spheres covering half of a plate. Its h_stop(24 deg) brackets the
// paper's 6.3 d most closely; the standard chute's speed is that of the slab.
v1::Scene silbert2003() {
  v1::Scene s = standard();
  s.set_base(v1::Scene::SPARSE);
  s.set_base_area_fraction(0.5);
  return s;
}

struct Preset {
  const char* name;
  v1::Scene (*make)();
};
constexpr Preset kPresets[] = {{"standard", standard},
                               {"initiation", initiation},
                               {"cessation", cessation},
                               {"silbert2003", silbert2003}};

}  // namespace

std::vector<std::string> preset_names() {
  std::vector<std::string> names;
  for (const Preset& p : kPresets) names.emplace_back(p.name);
  return names;
}

v1::Scene preset(const std::string& name) {
  std::string known;
  for (const Preset& p : kPresets) {
    if (p.name == name) return p.make();
    known += (known.empty() ? "" : ", ") + std::string(p.name);
  }
  throw SceneError("preset", "unknown preset '" + name + "' (known: " + known + ")");
}

}  // namespace chute::scenefile
