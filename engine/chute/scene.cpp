#include "chute/scene.hpp"

#include <algorithm>
#include <cmath>

#include "chute/errors.hpp"
#include "chute/tilt.hpp"

namespace chute {

namespace {

// Volume fraction of the jittered lattice the pile is poured from.
constexpr double kLatticeSpacing = 1.1;

// Places `count` mobile particles on a jittered lattice above height z0.
void pour(Particles& particles, const PeriodicBox& box, std::int64_t count, double z0, double polydispersity,
          Random& random) {
  const double a = kLatticeSpacing * (1.0 + polydispersity);
  const auto nx = static_cast<std::int64_t>(box.length_x / a);
  const auto ny = static_cast<std::int64_t>(box.length_y / a);
  const double ax = box.length_x / static_cast<double>(nx);
  const double ay = box.length_y / static_cast<double>(ny);
  auto next_id = static_cast<std::int32_t>(particles.size());
  for (std::int64_t k = 0; k < count; ++k) {
    const std::int64_t layer = k / (nx * ny);
    const std::int64_t in_layer = k % (nx * ny);
    const double jitter = 0.45 * (a - (1.0 + polydispersity));  // never closer than d_max
    // One draw per statement, the last component first: C++ leaves the
    // order of a call's arguments unspecified, and this is the order GCC
    // gave them (clang's is the reverse), so that a seed makes the pile the
    // campaigns ran with every compiler.
    const double jitter_y = random.uniform(-jitter, jitter);
    const double jitter_x = random.uniform(-jitter, jitter);
    const Vec3 r((static_cast<double>(in_layer % nx) + 0.5) * ax + jitter_x,
                 (static_cast<double>(in_layer / nx) + 0.5) * ay + jitter_y,
                 z0 + 0.5 * a + static_cast<double>(layer) * a);
    const double vz = 0.1 * random.normal();
    const double vy = 0.1 * random.normal();
    const double vx = 0.1 * random.normal();
    const Vec3 v(vx, vy, vz);
    const double d = draw_diameter(random, polydispersity);
    particles.add(r, v, Vec3::Zero(), d, sphere_mass(d), false, next_id++);
  }
}

double kinetic_energy_per_particle(const Simulation& sim) {
  const Energies e = sim.energies();
  return (e.kinetic_translational + e.kinetic_rotational) /
         static_cast<double>(sim.particles().mobile_count());
}

// Lets the poured particles fall and come to rest under contact damping
// raised by settle_damping_factor and friction settle_friction, then runs
// the real law for relax_time. Damping holds no force in a static pile, so
// the result is a rest state of the real law, reached in a fraction of the
// time; the friction while settling sets how dense the packing becomes.
Simulation settle(Particles particles, const SceneSpec& spec, const ProgressFn& progress, const char* stage) {
  double z_lo = INFINITY, z_hi = -INFINITY;
  for (std::size_t i = particles.fixed_count; i < particles.size(); ++i) {
    z_lo = std::min(z_lo, particles.position[i].z());
    z_hi = std::max(z_hi, particles.position[i].z());
  }
  // The lattice compacts by about 40 %; the top falls that far, from rest.
  const double fall_time = std::sqrt(2.0 * 0.4 * (z_hi - z_lo + 1.0)) + 1.0;

  EngineParameters prep = spec.engine;
  prep.time_step = preparation_time_step(spec);
  prep.contact.gamma_n *= spec.settle_damping_factor;
  prep.contact.gamma_t *= spec.settle_damping_factor;
  prep.contact.mu = spec.settle_friction;
  const PeriodicBox box{spec.length_x, spec.length_y};
  const double chunk_time = 0.1;
  const auto chunk = static_cast<std::int64_t>(std::ceil(chunk_time / prep.time_step));
  const auto fall_chunks = static_cast<std::int64_t>(std::ceil(fall_time / chunk_time));
  const auto settle_chunks = static_cast<std::int64_t>(std::ceil(spec.settle_time / chunk_time));
  const auto relax_chunks = static_cast<std::int64_t>(std::ceil(spec.relax_time / chunk_time));
  const double total = static_cast<double>(fall_chunks + settle_chunks + relax_chunks);
  std::int64_t done = 0;
  auto report = [&] {
    ++done;
    if (progress) progress(stage, static_cast<double>(done) / total);
  };

  Simulation damped(std::move(particles), box, prep, 0.0);
  const double drag_factor = std::exp(-spec.settle_drag * chunk_time);
  for (std::int64_t c = 0; c < fall_chunks + settle_chunks; ++c) {
    damped.run(chunk);
    if (spec.settle_drag > 0.0) {
      SimulationState state = damped.state();
      for (std::size_t i = state.particles.fixed_count; i < state.particles.size(); ++i) {
        state.particles.velocity[i] *= drag_factor;
        state.particles.angular_velocity[i] *= drag_factor;
      }
      damped = Simulation::restore(std::move(state));
    }
    report();
    if (c >= fall_chunks && kinetic_energy_per_particle(damped) < spec.settled_kinetic_energy) break;
  }
  prep.contact = spec.engine.contact;
  Simulation relaxed(damped.particles(), box, prep, 0.0, damped.contacts());
  done = fall_chunks + settle_chunks;
  for (std::int64_t c = 0; c < relax_chunks; ++c) {
    relaxed.run(chunk);
    report();
  }
  return relaxed;
}

// Highest point of the base: pouring starts above it.
double top_of_base(const Particles& particles) {
  double top = 0.0;
  for (std::size_t i = 0; i < particles.fixed_count; ++i)
    top = std::max(top, particles.position[i].z() + 0.5 * particles.diameter[i]);
  return top;
}

}  // namespace

double preparation_time_step(const SceneSpec& spec) {
  const double d_min = 1.0 - spec.polydispersity;
  ContactParameters damped = spec.engine.contact;
  damped.gamma_n *= spec.settle_damping_factor;
  return std::min(5.0 * spec.engine.time_step,
                  0.25 * stable_time_step(damped, d_min, spec.engine.max_impact_speed));
}

void validate(const SceneSpec& s) {
  auto require = [](bool ok, const char* field, const std::string& why) {
    if (!ok) throw InputError(field, why);
  };
  require(s.pile_count > 0, "N", "the number of particles must be > 0, got " + std::to_string(s.pile_count));
  require(s.pile_count <= 50'000'000, "N", "at most 50000000 particles, got " + std::to_string(s.pile_count));
  require_tilt(s.tilt_deg);
  require(s.polydispersity >= 0.0 && s.polydispersity <= 0.3, "polydispersity",
          "relative width must be in [0, 0.3], got " + format_number(s.polydispersity));
  require(s.slab_thickness > 0.0 && s.slab_thickness <= 20.0, "slab_thickness",
          "must be in (0, 20] d, got " + format_number(s.slab_thickness));
  require(s.base_diameter >= 0.5 && s.base_diameter <= 2.0, "base_diameter",
          "lambda = d_base / d must be in [0.5, 2], got " + format_number(s.base_diameter));
  require(s.base == BaseKind::slab ? s.base_diameter == 1.0 : true, "base_diameter",
          "a slab base is made of the pile's spheres (lambda = 1), got " + format_number(s.base_diameter));
  require(
      s.base_area_fraction > 0.0 && s.base_area_fraction <= 0.54, "base_area_fraction",
      "must be in (0, 0.54] (random addition stops near 0.547), got " + format_number(s.base_area_fraction));
  require(s.settle_friction >= 0.0 && s.settle_friction <= 10.0, "settle_friction",
          "must be in [0, 10], got " + format_number(s.settle_friction));
  require(s.settle_damping_factor >= 1.0 && s.settle_damping_factor <= 100.0, "settle_damping_factor",
          "must be in [1, 100], got " + format_number(s.settle_damping_factor));
  require(s.settle_time >= 0.0 && s.settle_time <= 1e4, "settle_time", "must be in [0, 1e4] tau");
  require(s.settle_drag >= 0.0 && s.settle_drag <= 1e3, "settle_drag",
          "must be in [0, 1e3] per tau, got " + format_number(s.settle_drag));
  require(s.relax_time >= 0.0 && s.relax_time <= 1e4, "relax_time", "must be in [0, 1e4] tau");
  require(std::isfinite(s.length_x), "length_x", "box length must be finite");
  require(std::isfinite(s.length_y), "length_y", "box length must be finite");
  require(s.settled_kinetic_energy > 0.0 && std::isfinite(s.settled_kinetic_energy), "settled_kinetic_energy",
          "must be positive, got " + format_number(s.settled_kinetic_energy));
  const double d_max = std::max(1.0, s.base_diameter) * (1.0 + s.polydispersity);
  validate(s.engine, 1.0 - s.polydispersity);
  CellGrid::check_box(PeriodicBox{s.length_x, s.length_y}, d_max + s.engine.skin);
}

Simulation build_scene(const SceneSpec& spec, const ProgressFn& progress) {
  validate(spec);
  const PeriodicBox box{spec.length_x, spec.length_y};
  Random random(spec.seed);
  Particles particles;
  if (spec.base == BaseKind::sparse)
    add_sparse_base(particles, box, spec.polydispersity, spec.base_diameter, spec.base_area_fraction, random);
  else if (spec.base == BaseKind::monolayer && spec.base_diameter != 1.0)
    add_sparse_base(particles, box, spec.polydispersity, spec.base_diameter, 0.0, random);  // saturated
  else
    add_monolayer_base(particles, box, spec.polydispersity, random);

  if (spec.base == BaseKind::slab) {
    // Pour enough for the slab and a margin, settle, keep what lies below the cut.
    const double slab_volume_fraction = 0.6;
    const double sphere_volume = 3.14159265358979323846 / 6.0;
    const auto slab_count = static_cast<std::int64_t>(
        std::ceil(1.3 * slab_volume_fraction * box.area() * spec.slab_thickness / sphere_volume));
    pour(particles, box, slab_count, top_of_base(particles), spec.polydispersity, random);
    Simulation slab = settle(std::move(particles), spec, progress, "settling the base slab");
    Particles base;
    const Particles& p = slab.particles();
    std::vector<std::size_t> keep;
    for (std::size_t i = 0; i < p.size(); ++i)
      if (p.is_fixed(i) || p.position[i].z() < spec.slab_thickness) keep.push_back(i);
    std::sort(keep.begin(), keep.end(), [&](std::size_t a, std::size_t b) { return p.id[a] < p.id[b]; });
    std::int32_t next_id = 0;
    for (std::size_t i : keep)
      base.add(p.position[i], Vec3::Zero(), Vec3::Zero(), p.diameter[i], p.mass[i], true, next_id++);
    particles = std::move(base);
  }

  pour(particles, box, spec.pile_count, top_of_base(particles), spec.polydispersity, random);
  Simulation pile = settle(std::move(particles), spec, progress, "settling the pile");

  // The run proper: the scene's own time step and tilt, from step 0,
  // with the settled contacts' history carried over.
  return Simulation(pile.particles(), box, spec.engine, spec.tilt_deg, pile.contacts());
}

BaseKind parse_base_kind(const std::string& name) {
  if (name == "monolayer") return BaseKind::monolayer;
  if (name == "slab") return BaseKind::slab;
  if (name == "sparse") return BaseKind::sparse;
  throw InputError("base", "unknown base kind '" + name + "' (expected 'monolayer', 'slab' or 'sparse')");
}

std::string to_string(BaseKind kind) {
  switch (kind) {
    case BaseKind::monolayer:
      return "monolayer";
    case BaseKind::sparse:
      return "sparse";
    default:
      return "slab";
  }
}

}  // namespace chute
