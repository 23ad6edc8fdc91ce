// chute-trade-study: what each setting of trade_settings.hpp costs in
// accuracy and what it gains in speed, measured on the same observables.
//
// Stages (each case writes one JSON file under --out and is skipped when
// its file exists, so an interrupted study resumes where it stopped):
//   collisions  head-on collisions at v_n = 0.1, 1, 3, sphere-sphere and
//               sphere-fixed: e_n and the contact time (deterministic)
//   pile        bulk phi of the standard pile (N = 2000 on 20 x 10) settled at 0 deg
//   flow        the standard chute at 24 deg: --approach tau, then --average
//               tau of 1-tau frames (mean and surface v_x, phi_bulk, bulk
//               T_x, stress ratio per frame; the report block-averages them)
//   ownpile     pile and flow again for a setting that runs on another's base
//               and pile (pile_from), on the ones its own scene pours
//   flowline    N = 500 and 1000 at 24 deg from a flowing start (20 tau at
//               30 deg): the kinetic energy per tau, and when it comes to rest
//   thick       a thick flow (N = 6000 on 20 x 10, h ~ 28 d) at 24 deg: each
//               seed's pile flowed --thick-source tau at the source setting,
//               then every setting from that same state: --thick-settle tau,
//               then --thick-average tau of 1-tau frames (as flow)
//   speed       wall time per tau of every setting from the paper setting's
//               steady state of the standard chute and from the thick flow's
//               state (seed 1), in alternated rounds (run it on a quiet
//               machine; it is never skipped: its file is rewritten)
// bench/trade_study_report.py turns the files into docs/speed-accuracy.md.
#include <fmt/core.h>
#include <fmt/ranges.h>
#include <omp.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include "chute/depth_profile.hpp"
#include "chute/errors.hpp"
#include "chute/flow_state.hpp"
#include "chute/pile_measures.hpp"
#include "chute/pile_summary.hpp"
#include "chute/scene.hpp"
#include "trade_settings.hpp"

namespace {

using namespace chute;
using chute::bench::TradeSetting;
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

struct Options {
  std::string out = "bench/trade-study";
  std::vector<std::string> stages = {"collisions", "pile", "flow", "ownpile", "flowline", "thick"};
  std::vector<std::string> only;  // setting names; empty: all
  std::vector<std::uint64_t> seeds = {1, 2, 3};
  double approach = 100.0;  // [tau]
  double average = 200.0;   // [tau]
  double flowline_time = 300.0;
  double thick_source = 500.0;  // [tau] at kThickSource before the settings take over
  double thick_settle = 10.0;   // [tau] of each setting before its frames
  double thick_average = 100.0;
  int speed_rounds = 3;
  double speed_time = 5.0;  // [tau] timed per round
};

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

std::int64_t steps_for(double time, const Simulation& sim) {
  return std::llround(time / sim.parameters().time_step);
}

void write_json(const fs::path& path, const std::string& body) {
  fs::create_directories(path.parent_path());
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp);
    out << body << "\n";
    if (!out) throw std::runtime_error("cannot write " + tmp.string());
  }
  fs::rename(tmp, path);
  fmt::print(stderr, "wrote {}\n", path.string());
}

std::string header(const TradeSetting& s) {
  const EngineParameters p = bench::parameters_of(s);
  return fmt::format(
      "\"setting\": \"{}\", \"k_n\": {}, \"gamma_n\": {:.6g}, \"time_step\": {}, \"skin\": {}, "
      "\"max_impact_speed\": {}, \"pile_from\": \"{}\", \"threads\": {}",
      s.name, p.contact.k_n, p.contact.gamma_n, p.time_step, p.skin, p.max_impact_speed,
      s.pile_from.empty() ? s.name : s.pile_from, omp_get_max_threads());
}

// --- collisions -------------------------------------------------------------

struct CollisionResult {
  double restitution, duration, max_overlap;
};

// A unit sphere meets another (free, equal mass) or a fixed one head-on at
// relative speed v, without gravity. The duration runs from the first
// touch (known: free flight) to the last (extrapolated back from the
// rebound at constant speed), so it is not rounded to whole steps.
CollisionResult collide(const TradeSetting& s, double v, bool fixed) {
  EngineParameters p = bench::parameters_of(s);
  p.gravity = 0.0;
  const double gap = 0.02;
  Particles q;
  q.add(Vec3(5.0, 5.0, 5.0), fixed ? Vec3::Zero() : Vec3(0.5 * v, 0, 0), Vec3::Zero(), 1.0, 1.0, fixed, 0);
  q.add(Vec3(6.0 + gap, 5.0, 5.0), Vec3(fixed ? -v : -0.5 * v, 0, 0), Vec3::Zero(), 1.0, 1.0, false, 1);
  Simulation sim(q, PeriodicBox{20.0, 20.0}, p, 0.0);
  double max_overlap = 0.0;
  bool touched = false;
  for (int after = 0; after < 5 && sim.step_count() < 10'000'000;) {
    sim.step();
    if (sim.last_contacts().contact_count > 0) {
      touched = true;
      max_overlap = std::max(max_overlap, sim.last_contacts().max_overlap_ratio);
    } else if (touched) {
      ++after;
    }
  }
  const Particles& r = sim.particles();
  const std::size_t a = r.id[0] == 0 ? 0 : 1, b = 1 - a;
  const double separation = r.position[b].x() - r.position[a].x();
  const double rebound = r.velocity[b].x() - r.velocity[a].x();
  const double t_end = sim.time() - (separation - 1.0) / rebound;
  return {rebound / v, t_end - gap / v, max_overlap};
}

void collisions(const TradeSetting& s, const fs::path& file) {
  std::string rows;
  for (const bool fixed : {false, true})
    for (const double v : {0.1, 1.0, 3.0}) {
      const char* partner = fixed ? "fixed" : "sphere";
      CollisionResult c{};
      try {
        c = collide(s, v, fixed);
      } catch (const IntegrationError& e) {  // a setting too soft or too coarse for this impact: a result too
        rows += fmt::format("{}{{\"partner\": \"{}\", \"v_n\": {}, \"failed\": \"{}\"}}",
                            rows.empty() ? "" : ", ", partner, v, e.what());
        continue;
      }
      rows += fmt::format(
          "{}{{\"partner\": \"{}\", \"v_n\": {}, \"e_n\": {:.9g}, \"contact_time\": {:.9g}, "
          "\"steps_per_contact\": {:.4g}, \"max_overlap\": {:.6g}}}",
          rows.empty() ? "" : ", ", partner, v, c.restitution, c.duration, c.duration / s.time_step,
          c.max_overlap);
    }
  write_json(file, fmt::format("{{{}, \"collisions\": [{}]}}", header(s), rows));
}

// --- the standard chute -----------------------------------------------------

SceneSpec standard_spec(const TradeSetting& s, std::int64_t n, double tilt, std::uint64_t seed) {
  SceneSpec spec;
  spec.pile_count = n;
  spec.tilt_deg = tilt;
  spec.seed = seed;
  spec.engine = bench::parameters_of(s);
  return spec;
}

// Bulk: the bins of measure_pile's phi (kBulkLow to kBulkHigh of the height).
struct Bulk {
  double temperature_x, stress_ratio;
};
Bulk bulk_of(const ProfileFrame& f, double height) {
  double tx = 0.0, weight = 0.0, xz = 0.0, zz = 0.0;
  for (std::size_t b = 0; b < f.bins(); ++b) {
    if (f.z[b] < kBulkLow * height || f.z[b] > kBulkHigh * height) continue;
    tx += f.volume_fraction[b] * f.temperature_x[b];
    weight += f.volume_fraction[b];
    xz += f.stress(kXZ, b);
    zz += f.stress(kZZ, b);
  }
  return {weight > 0.0 ? tx / weight : 0.0, zz > 0.0 ? -xz / zz : 0.0};
}

PileMeasures measures(const ProfileFrame& f, const Simulation& sim) {
  return measure_pile(f, static_cast<double>(sim.particles().mobile_count()) * std::numbers::pi / 6.0,
                      sim.box().area(), sim.parameters().gravity);
}

// The thick flow's source states are made at one setting (the `fast` preset
// of the study's first rounds); from there each setting integrates its own way.
constexpr const char* kThickSource = "dt2.5e-3";
constexpr std::int64_t kThickCount = 6000;

const TradeSetting& setting_named(const std::string& name) {
  static const std::vector<TradeSetting> all = bench::trade_settings();
  for (const TradeSetting& s : all)
    if (s.name == name) return s;
  throw InputError("setting", "no setting named " + name);
}

// Seed `seed`'s thick pile after `time` tau at 24 deg at kThickSource.
SimulationState thick_source(std::uint64_t seed, double time) {
  Simulation sim = build_scene(standard_spec(setting_named(kThickSource), kThickCount, 24.0, seed));
  sim.run(steps_for(time, sim));
  return sim.state();
}

// A simulation from `state` integrated by setting `s` (the skin may differ).
Simulation continued(const SimulationState& state, const TradeSetting& s, double skin) {
  SimulationState start = state;
  start.parameters = bench::parameters_of(s);
  start.parameters.skin = skin;
  return Simulation(start.particles, start.box, start.parameters, start.tilt_deg, start.contacts);
}

// Setting `s`'s chute of N = n at `tilt`, poured as its pile_from says.
Simulation prepared(const TradeSetting& s, std::int64_t n, double tilt, std::uint64_t seed) {
  if (s.pile_from.empty()) return build_scene(standard_spec(s, n, tilt, seed));
  return continued(build_scene(standard_spec(setting_named(s.pile_from), n, tilt, seed)).state(), s, s.skin);
}

// Frames of `frame_time` for `total` tau; each frame's numbers as JSON arrays.
std::string profile_series(Simulation& sim, double frame_time, double total) {
  const std::int64_t window = steps_for(frame_time, sim);
  ProfileSpec spec;
  spec.window = window;
  spec.every = std::max<std::int64_t>(1, window / 100);
  spec.height = 40.0;
  DepthProfiler profiler(spec, sim);
  std::map<std::string, std::vector<double>> series;
  const auto frames = static_cast<int>(std::llround(total / frame_time));
  const auto t0 = Clock::now();
  for (int k = 0; k < frames; ++k) {
    while (!profiler.frame_ready()) {
      sim.step();
      if (profiler.due(sim.step_count())) profiler.sample(sim);
    }
    const ProfileFrame f = profiler.take_frame();
    const PileMeasures m = measures(f, sim);
    const Bulk bulk = bulk_of(f, m.height);
    series["time"].push_back(f.end_time);
    series["mean_vx"].push_back(m.depth_averaged_velocity);
    series["surface_vx"].push_back(m.surface_velocity);
    series["phi_bulk"].push_back(m.bulk_volume_fraction);
    series["bulk_temperature_x"].push_back(bulk.temperature_x);
    series["stress_ratio"].push_back(bulk.stress_ratio);
    series["height"].push_back(m.height);
    series["kinetic_energy"].push_back(summarize(sim).kinetic_energy_per_particle);
  }
  std::string body =
      fmt::format("\"frame_time\": {}, \"wall_seconds\": {:.4g}", frame_time, seconds_since(t0));
  for (const auto& [name, values] : series)
    body += fmt::format(", \"{}\": [{:.8g}]", name, fmt::join(values, ", "));
  return body;
}

void pile(const TradeSetting& s, std::uint64_t seed, const fs::path& file) {
  const auto t0 = Clock::now();
  Simulation sim = prepared(s, 2000, 0.0, seed);
  const double prep = seconds_since(t0);
  // A static pile: 5 frames of 1 tau, whose mean the report takes.
  const std::string series = profile_series(sim, 1.0, 5.0);
  write_json(file, fmt::format("{{{}, \"seed\": {}, \"preparation_seconds\": {:.4g}, {}}}", header(s), seed,
                               prep, series));
}

void flow(const TradeSetting& s, std::uint64_t seed, const Options& o, const fs::path& file) {
  const auto t0 = Clock::now();
  Simulation sim = prepared(s, 2000, 24.0, seed);
  sim.run(steps_for(o.approach, sim));
  const double approach_seconds = seconds_since(t0);
  const std::string series = profile_series(sim, 1.0, o.average);
  write_json(file, fmt::format("{{{}, \"seed\": {}, \"approach\": {}, \"approach_seconds\": {:.4g}, {}}}",
                               header(s), seed, o.approach, approach_seconds, series));
}

void flowline(const TradeSetting& s, std::int64_t n, const Options& o, const fs::path& file) {
  Simulation sim = prepared(s, n, 30.0, 1);
  sim.run(steps_for(20.0, sim));
  sim.set_tilt_deg(24.0);
  std::vector<double> kinetic;
  double rest_time = -1.0;
  const double rest = FlowCriteria{}.rest_kinetic_energy;
  const auto per_tau = steps_for(1.0, sim);
  for (int t = 1; t <= static_cast<int>(o.flowline_time); ++t) {
    sim.run(per_tau);
    kinetic.push_back(summarize(sim).kinetic_energy_per_particle);
    if (kinetic.back() < rest) {
      if (rest_time < 0.0) rest_time = t;
    } else {
      rest_time = -1.0;
    }
    // At rest for 10 tau: stopped (a pile at rest does not restart at a fixed tilt).
    if (rest_time > 0.0 && t - rest_time >= 10.0) break;
  }
  write_json(file, fmt::format("{{{}, \"pile_count\": {}, \"seed\": 1, \"tilt_deg\": 24, \"start\": "
                               "\"20 tau at 30 deg\", \"rest_time\": {}, \"kinetic_energy\": [{:.6g}]}}",
                               header(s), n, rest_time, fmt::join(kinetic, ", ")));
}

void thick(const TradeSetting& s, const SimulationState& source, std::uint64_t seed, const Options& o,
           const fs::path& file) {
  Simulation sim = continued(source, s, s.skin);
  const auto t0 = Clock::now();
  sim.run(steps_for(o.thick_settle, sim));
  const double settle_seconds = seconds_since(t0);
  const std::string series = profile_series(sim, 1.0, o.thick_average);
  write_json(file,
             fmt::format("{{{}, \"seed\": {}, \"pile_count\": {}, \"tilt_deg\": 24, \"source\": \"{}\", "
                         "\"source_time\": {}, \"settle\": {}, \"settle_seconds\": {:.4g}, {}}}",
                         header(s), seed, kThickCount, kThickSource, o.thick_source, o.thick_settle,
                         settle_seconds, series));
}

// --- speed ------------------------------------------------------------------

// The CPU, as /proc/cpuinfo names it: timings are only comparable on one.
std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("model name", 0) == 0) return line.substr(line.find(':') + 2);
  return "unknown";
}

// Seconds per tau of each setting and skin from `state`, timed in rounds
// that alternate the settings; JSON rows keyed by setting.
std::string time_settings(const std::vector<TradeSetting>& settings, const SimulationState& state,
                          const Options& o, const std::string& label) {
  // The skin changes no force, so each setting is also timed with a smaller
  // and a larger one: the report takes the fastest.
  constexpr double kSkinFactors[] = {0.6, 1.0, 1.6};
  std::map<std::string, std::vector<double>> seconds_per_tau;
  std::map<std::string, std::vector<double>> steps_per_build;
  const auto key = [](const TradeSetting& s, double skin) { return fmt::format("{}@{:.3g}", s.name, skin); };
  for (int round = 0; round < o.speed_rounds; ++round)
    for (const TradeSetting& s : settings)
      for (const double factor : kSkinFactors) {
        try {
          Simulation sim = continued(state, s, std::min(1.0, s.skin * factor));
          sim.run(steps_for(1.0, sim));  // the new step and stiffness settle in
          const auto builds = static_cast<std::int64_t>(sim.neighbour_list().build_count());
          const std::int64_t steps = steps_for(o.speed_time, sim);
          const auto t0 = Clock::now();
          sim.run(steps);
          const std::string k = key(s, sim.parameters().skin);
          seconds_per_tau[k].push_back(seconds_since(t0) / o.speed_time);
          const auto built = static_cast<std::int64_t>(sim.neighbour_list().build_count()) - builds;
          steps_per_build[k].push_back(static_cast<double>(steps) /
                                       static_cast<double>(std::max<std::int64_t>(1, built)));
          fmt::print(stderr, "{} round {} {:20} {:.4g} s/tau\n", label, round + 1, k,
                     seconds_per_tau[k].back());
        } catch (const IntegrationError& e) {  // a setting that cannot integrate this state has no speed
          fmt::print(stderr, "{} round {} {}: {}\n", label, round + 1, s.name, e.what());
        }
      }
  std::string rows;
  for (const TradeSetting& s : settings) {
    std::string skins;
    for (const double factor : kSkinFactors) {
      const double skin = std::min(1.0, s.skin * factor);
      const std::string k = key(s, skin);
      if (seconds_per_tau[k].empty()) continue;
      skins += fmt::format(
          "{}{{\"skin\": {:.3g}, \"seconds_per_tau\": [{:.5g}], \"steps_per_list_build\": [{:.4g}]}}",
          skins.empty() ? "" : ", ", skin, fmt::join(seconds_per_tau[k], ", "),
          fmt::join(steps_per_build[k], ", "));
    }
    if (skins.empty()) continue;
    rows +=
        fmt::format("{}\"{}\": {{{}, \"skins\": [{}]}}", rows.empty() ? "" : ", ", s.name, header(s), skins);
  }
  return rows;
}

void speed(const std::vector<TradeSetting>& settings, const Options& o, const fs::path& file) {
  // One flowing state for every setting: the paper's chute after its approach.
  const TradeSetting paper = bench::trade_settings().front();
  Simulation source = build_scene(standard_spec(paper, 2000, 24.0, 1));
  source.run(steps_for(o.approach, source));
  const std::string chute = time_settings(settings, source.state(), o, "chute2000");
  const std::string thick = time_settings(settings, thick_source(1, o.thick_source), o, "thick6000");
  write_json(file, fmt::format("{{\"cpu\": \"{}\", \"pile_count\": 2000, \"timed_tau\": {}, \"rounds\": {}, "
                               "\"settings\": {{{}}}, \"thick\": {{\"pile_count\": {}, \"source\": \"{}\", "
                               "\"source_time\": {}, \"settings\": {{{}}}}}}}",
                               cpu_model(), o.speed_time, o.speed_rounds, chute, kThickCount, kThickSource,
                               o.thick_source, thick));
}

int run(const Options& o) {
  std::vector<TradeSetting> settings;
  for (const TradeSetting& s : bench::trade_settings())
    if (o.only.empty() || std::find(o.only.begin(), o.only.end(), s.name) != o.only.end())
      settings.push_back(s);
  if (settings.empty()) throw InputError("only", "names no setting of the study");
  const fs::path out = o.out;
  const auto pending = [](const fs::path& f) { return !fs::exists(f); };
  // A setting that cannot integrate a case is a result too: the file says how it failed.
  const auto attempt = [](const TradeSetting& s, const fs::path& file, const auto& measure) {
    try {
      measure();
    } catch (const IntegrationError& e) {
      write_json(file, fmt::format("{{{}, \"failed\": \"{}\"}}", header(s), e.what()));
    }
  };
  for (const std::string& stage : o.stages) {
    if (stage == "speed") {
      speed(settings, o, out / "speed.json");
      continue;
    }
    if (stage == "thick") {
      // Seeds outer: each source state is made once and kept while every setting runs from it.
      for (const std::uint64_t seed : o.seeds) {
        std::optional<SimulationState> source;
        for (const TradeSetting& s : settings)
          if (const fs::path f = out / s.name / fmt::format("thick-seed{}.json", seed); pending(f)) {
            if (!source) source = thick_source(seed, o.thick_source);
            attempt(s, f, [&] { thick(s, *source, seed, o, f); });
          }
      }
      continue;
    }
    for (const TradeSetting& s : settings) {
      const fs::path dir = out / s.name;
      if (stage == "collisions") {
        if (pending(dir / "collisions.json")) collisions(s, dir / "collisions.json");
      } else if (stage == "pile") {
        for (const std::uint64_t seed : o.seeds)
          if (const fs::path f = dir / fmt::format("pile-seed{}.json", seed); pending(f))
            attempt(s, f, [&] { pile(s, seed, f); });
      } else if (stage == "flow") {
        for (const std::uint64_t seed : o.seeds)
          if (const fs::path f = dir / fmt::format("flow-seed{}.json", seed); pending(f))
            attempt(s, f, [&] { flow(s, seed, o, f); });
      } else if (stage == "ownpile") {
        // A setting that runs on another's pile, here on the one its own scene pours.
        if (s.pile_from.empty()) continue;
        TradeSetting own = s;
        own.pile_from.clear();
        for (const std::uint64_t seed : o.seeds) {
          if (const fs::path f = dir / fmt::format("pile-ownpile-seed{}.json", seed); pending(f))
            attempt(own, f, [&] { pile(own, seed, f); });
          if (const fs::path f = dir / fmt::format("flow-ownpile-seed{}.json", seed); pending(f))
            attempt(own, f, [&] { flow(own, seed, o, f); });
        }
      } else if (stage == "flowline") {
        for (const std::int64_t n : {500, 1000})
          if (const fs::path f = dir / fmt::format("flowline-N{}.json", n); pending(f))
            attempt(s, f, [&] { flowline(s, n, o, f); });
      } else {
        throw InputError("stage", "unknown stage '" + stage +
                                      "' (collisions, pile, flow, ownpile, flowline, thick, speed)");
      }
    }
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  CLI::App app{"Measures what each time step and stiffness costs in accuracy and gains in speed."};
  app.add_option("--out", o.out, "folder of the results (one JSON file per case)")->capture_default_str();
  app.add_option("--stage", o.stages, "collisions, pile, flow, ownpile, flowline, thick, speed")
      ->capture_default_str();
  app.add_option("--only", o.only, "settings to run (names from trade_settings.hpp)");
  app.add_option("--seeds", o.seeds, "seeds of the pile and flow cases")->capture_default_str();
  app.add_option("--approach", o.approach, "tau of flow before averaging")->capture_default_str();
  app.add_option("--average", o.average, "tau averaged, in 1-tau frames")->capture_default_str();
  app.add_option("--thick-source", o.thick_source, "tau of the thick pile's flow before the settings")
      ->capture_default_str();
  app.add_option("--thick-settle", o.thick_settle, "tau of each setting before its thick-flow frames")
      ->capture_default_str();
  app.add_option("--thick-average", o.thick_average, "tau of thick-flow frames")->capture_default_str();
  app.add_option("--speed-rounds", o.speed_rounds, "alternated timing rounds")->capture_default_str();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  try {
    return run(o);
  } catch (const InputError& e) {
    fmt::print(stderr, "chute-trade-study: invalid input: {}\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    fmt::print(stderr, "chute-trade-study: {}\n", e.what());
    return 1;
  }
}
