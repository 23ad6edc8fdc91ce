#pragma once
// Building a chute scene in one call: a rough base from a seed, a pile of N
// particles poured and settled on it at theta = 0, then tilted. The same
// specification and seed give the same base and pile bit for bit.
#include <cstdint>
#include <functional>
#include <string>

#include "chute/parameters.hpp"
#include "chute/rough_base.hpp"
#include "chute/simulation.hpp"

namespace chute {

struct SceneSpec {
  double length_x = 20.0;          // L_x [d]
  double length_y = 10.0;          // L_y [d]
  std::int64_t pile_count = 6000;  // N, mobile particles
  double tilt_deg = 24.0;          // theta after settling
  std::uint64_t seed = 1;
  double polydispersity = 0.0;  // relative half-width of a uniform diameter distribution
  BaseKind base = BaseKind::slab;
  double slab_thickness = 2.0;  // [d] above the monolayer, for BaseKind::slab
  // lambda = d_base / d of the glued spheres, for BaseKind::monolayer and
  // sparse. A monolayer with lambda != 1 is a saturated sparse base (on the plate).
  double base_diameter = 1.0;
  // The plane's fraction covered by the glued spheres, for BaseKind::sparse.
  double base_area_fraction = 0.5;
  EngineParameters engine;

  // Pouring and settling (preparation only; the run then starts at step 0).
  // Contact damping (gamma_n, gamma_t) is multiplied by this while settling:
  // a static pile's forces hold no damping, so the settled state is one of
  // the real law, reached sooner.
  double settle_damping_factor = 10.0;
  // Friction coefficient while settling. Pouring with the full mu = 0.5
  // leaves a loose packing (phi ~ 0.59) that fails when tilted to 15 deg and
  // jams again; mu = 0 gives random close packing (phi ~ 0.64) that does
  // not flow at 24 deg. 0.25 gives the paper's phi ~ 0.60, at rest at
  // 15 deg and flowing at 24 deg (docs/physics.md has the measurements).
  double settle_friction = 0.25;
  // A global drag while settling [1 / tau]: after each 0.1 tau of the
  // damped settling every velocity and spin is multiplied by
  // exp(-settle_drag * 0.1 tau). Contact damping alone leaves a thick pile's
  // slow vertical mode ("breathing") ringing for tens of tau: its damping
  // vanishes with the overlaps, which are small near the top. 0: none.
  double settle_drag = 0.0;
  double settle_time = 5.0;              // [tau] after the fall, at most
  double relax_time = 1.0;               // [tau] under the real law afterwards
  double settled_kinetic_energy = 1e-5;  // per particle [m g d]: settled when below
};

// Refuses a bad specification with an InputError naming the field.
void validate(const SceneSpec& spec);

// Reports preparation progress: a stage name and the fraction done in [0, 1].
using ProgressFn = std::function<void(const std::string& stage, double fraction)>;

Simulation build_scene(const SceneSpec& spec, const ProgressFn& progress = {});

// The preparation's time step: larger than the run's, as settling needs no
// accuracy in time, but well inside the stability limit.
double preparation_time_step(const SceneSpec& spec);

BaseKind parse_base_kind(const std::string& name);
std::string to_string(BaseKind kind);

}  // namespace chute
