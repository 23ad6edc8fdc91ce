#include "chuted/run_origin.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <optional>

#include "chute/errors.hpp"
#include "chute/state_checksum.hpp"
#include "chute_io/checkpoint.hpp"
#include "chute_io/lammps_data.hpp"
#include "chute_scenejson/scene_error.hpp"
#include "chute_scenejson/scene_json.hpp"
#include "chuted/run_dir.hpp"

namespace chute::server {

namespace fs = std::filesystem;

namespace {

// The Scene fields a saved state fixes: its particles, its base, its box
// (those that `state_scene` knows: a LAMMPS data file says nothing of the
// seed or how its base was made).
void check_fixed_fields(const v1::Scene& asked, const v1::Scene& state_scene, const std::string& what) {
  const auto refuse = [&](const std::string& field, const std::string& value) {
    throw OriginError{"start_run.scene." + field,
                      "cannot change in a run from " + what + " (the state has " + value + ")"};
  };
  if (asked.has_pile_count() && state_scene.has_pile_count() &&
      asked.pile_count() != state_scene.pile_count())
    refuse("pile_count", std::to_string(state_scene.pile_count()));
  if (asked.has_length_x() && state_scene.has_length_x() && asked.length_x() != state_scene.length_x())
    refuse("length_x", format_number(state_scene.length_x()));
  if (asked.has_length_y() && state_scene.has_length_y() && asked.length_y() != state_scene.length_y())
    refuse("length_y", format_number(state_scene.length_y()));
  if (asked.has_seed() && state_scene.has_seed() && asked.seed() != state_scene.seed())
    refuse("seed", std::to_string(state_scene.seed()));
  if (asked.has_polydispersity() && state_scene.has_polydispersity() &&
      asked.polydispersity() != state_scene.polydispersity())
    refuse("polydispersity", format_number(state_scene.polydispersity()));
  if (asked.base() != v1::Scene::BASE_UNSPECIFIED && state_scene.base() != v1::Scene::BASE_UNSPECIFIED &&
      asked.base() != state_scene.base())
    refuse("base", v1::Scene::Base_Name(state_scene.base()));
  if (asked.has_slab_thickness() && state_scene.has_slab_thickness() &&
      asked.slab_thickness() != state_scene.slab_thickness())
    refuse("slab_thickness", format_number(state_scene.slab_thickness()));
  if (asked.has_base_diameter() && state_scene.has_base_diameter() &&
      asked.base_diameter() != state_scene.base_diameter())
    refuse("base_diameter", format_number(state_scene.base_diameter()));
  if (asked.has_base_area_fraction() && state_scene.has_base_area_fraction() &&
      asked.base_area_fraction() != state_scene.base_area_fraction())
    refuse("base_area_fraction", format_number(state_scene.base_area_fraction()));
}

// The source scene with the asked fields on top; the tilt, when not asked
// for, is the one the state was integrated with last.
scenefile::RunConfig merged_config(const v1::Scene& source, const v1::Scene& asked, double state_tilt) {
  v1::Scene scene = source;
  scene.clear_tilt_deg();
  scene.MergeFrom(asked);
  if (!asked.has_tilt_deg()) scene.set_tilt_deg(state_tilt);
  try {
    return scenefile::to_run_config(scene);
  } catch (const scenefile::SceneError& e) {
    throw OriginError{"start_run.scene." + e.field(), e.reason()};
  }
}

void check_state_matches(const SimulationState& state, const v1::Scene& scene, const std::string& what) {
  const auto mobile = static_cast<std::int64_t>(state.particles.mobile_count());
  if (mobile != scene.pile_count())
    throw OriginError{"start_run", what + " holds " + std::to_string(mobile) +
                                       " mobile particles, its scene says " +
                                       std::to_string(scene.pile_count())};
}

chute_io::CheckpointContents read_state(const std::string& path, const std::string& field) {
  try {
    return chute_io::read_checkpoint(path);
  } catch (const std::exception& e) {
    throw OriginError{field, e.what()};
  }
}

// What a bare state (no scene of its own) fixes: N and the box.
v1::Scene geometry_of(const Particles& particles, const PeriodicBox& box) {
  v1::Scene fixed;
  fixed.set_pile_count(static_cast<std::int64_t>(particles.mobile_count()));
  fixed.set_length_x(box.length_x);
  fixed.set_length_y(box.length_y);
  return fixed;
}

// The asked scene with N and the box of a bare state, checked against it.
scenefile::RunConfig config_for_bare_state(const v1::Scene& asked, const scenefile::RunConfig& requested,
                                           const v1::Scene& fixed, const std::string& what) {
  check_fixed_fields(asked, fixed, what);
  scenefile::RunConfig config = requested;
  config.scene.pile_count = fixed.pile_count();
  config.scene.length_x = fixed.length_x();
  config.scene.length_y = fixed.length_y();
  return config;
}

// The checkpoints a run keeps, by step: kept ones (checkpoint-<step>.h5),
// the periodic one, the final state and its own origin.
std::map<std::int64_t, std::string> saved_states(const RunPaths& paths) {
  std::map<std::int64_t, std::string> states;
  std::error_code ec;
  for (const auto& path : {paths.origin, paths.checkpoint, paths.final_state})
    if (exists(path)) states[chute_io::read_checkpoint_step(path)] = path;
  for (const auto& entry : fs::directory_iterator(paths.dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("checkpoint-", 0) != 0 || entry.path().extension() != ".h5") continue;
    const std::string digits = name.substr(11, name.size() - 11 - 3);
    if (digits.empty() || digits.find_first_not_of("0123456789") != std::string::npos) continue;
    states[std::stoll(digits)] = entry.path().string();
  }
  return states;
}

StartingState from_fork(const std::string& run_dir, const v1::StartRun& start) {
  const v1::Fork& fork = start.fork();
  if (run_number(fork.run_id()) == 0)
    throw OriginError{"start_run.fork.run_id", "no run " + fork.run_id() + " on this server"};
  const RunPaths source = run_paths(run_dir, fork.run_id());
  if (!exists(source.scene))
    throw OriginError{"start_run.fork.run_id", "no run " + fork.run_id() + " on this server"};
  std::map<std::int64_t, std::string> states;
  try {
    states = saved_states(source);
  } catch (const std::exception& e) {
    throw OriginError{"start_run.fork.run_id",
                      std::string("a saved state of ") + fork.run_id() + " is unreadable: " + e.what()};
  }
  auto chosen = states.end();
  if (fork.has_at_step()) {
    chosen = states.upper_bound(fork.at_step());
    if (chosen == states.begin())
      throw OriginError{"start_run.fork.at_step", fork.run_id() + " has no saved state at or before step " +
                                                      std::to_string(fork.at_step()) +
                                                      " (checkpoint it, or fork without at_step)"};
    --chosen;
  } else {
    if (states.empty())
      throw OriginError{"start_run.fork.run_id",
                        fork.run_id() + " has no saved state yet (checkpoint it first)"};
    chosen = std::prev(states.end());
  }
  chute_io::CheckpointContents saved = read_state(chosen->second, "start_run.fork");
  // checkpoint.h5 is replaced as the source runs: it may have moved on since
  // its step was read, past the step asked for.
  if (saved.state.step != chosen->first)
    throw OriginError{"start_run.fork", fork.run_id() + "'s checkpoint moved on while it was read (step " +
                                            std::to_string(chosen->first) + ", now " +
                                            std::to_string(saved.state.step) + "): ask again"};
  const v1::Scene source_scene = scenefile::scene_from_json(read_file(source.scene), source.scene);
  check_fixed_fields(start.scene(), source_scene, "a fork");
  StartingState s;
  s.config = merged_config(source_scene, start.scene(), saved.state.tilt_deg);
  s.origin.set_run_id(fork.run_id());
  s.origin.set_file(fs::path(chosen->second).filename().string());
  s.state = std::move(saved.state);
  return s;
}

StartingState from_checkpoint_file(const v1::StartRun& start, const scenefile::RunConfig& requested) {
  const std::string& path = start.checkpoint_file();
  chute_io::CheckpointContents saved = read_state(path, "start_run.checkpoint_file");
  // A checkpoint written by chuted holds its run's complete scene: a run
  // from it is a fork from a file. Otherwise the asked scene, with the
  // particle count and the box of the state.
  std::optional<v1::Scene> source;
  try {
    source = scenefile::scene_from_json(saved.info.scene_description, path);
  } catch (const std::exception&) {
  }
  StartingState s;
  if (source) {
    check_fixed_fields(start.scene(), *source, path);
    s.config = merged_config(*source, start.scene(), saved.state.tilt_deg);
  } else {
    s.config = config_for_bare_state(start.scene(), requested,
                                     geometry_of(saved.state.particles, saved.state.box), path);
  }
  check_state_matches(saved.state, scenefile::to_proto(s.config), path);
  s.origin.set_file(fs::absolute(path).string());
  s.state = std::move(saved.state);
  return s;
}

StartingState from_lammps_data(const v1::StartRun& start, const scenefile::RunConfig& requested) {
  const std::string& path = start.lammps_data_file();
  chute_io::LammpsData data;
  try {
    data = chute_io::read_lammps_data(path);
  } catch (const std::exception& e) {
    throw OriginError{"start_run.lammps_data_file", e.what()};
  }
  StartingState s;
  s.config = config_for_bare_state(start.scene(), requested, geometry_of(data.particles, data.box), path);
  try {
    // Built once here, so that a bad file is refused before the run exists;
    // its forces of step 0 make the saved state complete.
    const Simulation sim(std::move(data.particles), data.box, s.config.scene.engine, s.config.scene.tilt_deg);
    s.state = sim.state();
  } catch (const InputError& e) {
    throw OriginError{"start_run.lammps_data_file", e.field() + ": " + e.reason()};
  } catch (const std::exception& e) {
    throw OriginError{"start_run.lammps_data_file", e.what()};
  }
  s.origin.set_file(fs::absolute(path).string());
  return s;
}

// A run in another time step than its state's goes on at the state's time:
// its steps count in its own time step, so that time = step * dt holds for
// it too (the ratio of the two time steps must make a whole step).
void renumber_for_time_step(SimulationState& state, double time_step) {
  const double old_step = state.parameters.time_step;
  if (state.step == 0 || old_step == time_step || !(old_step > 0.0) || !(time_step > 0.0)) return;
  const double time = static_cast<double>(state.step) * old_step;
  const double steps = time / time_step;
  const double whole = std::round(steps);
  if (std::abs(steps - whole) > 1e-6 * std::max(1.0, whole) || whole > 9.0e15)
    throw OriginError{"start_run.scene.time_step",
                      "the state's time, t = " + format_number(time) + " tau (step " +
                          std::to_string(state.step) + " of dt = " + format_number(old_step) +
                          "), is not a whole number of steps of dt = " + format_number(time_step)};
  state.step = static_cast<std::int64_t>(whole);
}

}  // namespace

StartingState starting_state(const std::string& run_dir, const v1::StartRun& start,
                             const scenefile::RunConfig& requested) {
  StartingState s;
  switch (start.origin_case()) {
    case v1::StartRun::kFork:
      s = from_fork(run_dir, start);
      break;
    case v1::StartRun::kCheckpointFile:
      s = from_checkpoint_file(start, requested);
      break;
    case v1::StartRun::kLammpsDataFile:
      s = from_lammps_data(start, requested);
      break;
    default:
      throw OriginError{"start_run", "no saved state to start from"};
  }
  renumber_for_time_step(s.state, s.config.scene.engine.time_step);
  s.origin.set_step(s.state.step);
  s.origin.set_state_checksum(chute::state_checksum_hex(s.state));
  if (start.has_run_time() && start.run_time() / s.config.scene.engine.time_step > 1e15)
    throw OriginError{"start_run.run_time", "too many steps"};
  // The engine's own checks of the state with the new parameters.
  try {
    SimulationState probe = s.state;
    probe.parameters = s.config.scene.engine;
    probe.tilt_deg = s.config.scene.tilt_deg;
    (void)Simulation::restore(std::move(probe));
  } catch (const InputError& e) {
    throw OriginError{"start_run.scene." + e.field(), e.reason()};
  } catch (const std::exception& e) {
    throw OriginError{"start_run", e.what()};
  }
  return s;
}

}  // namespace chute::server
