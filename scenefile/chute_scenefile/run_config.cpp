#include "chute_scenefile/run_config.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string_view>
#include <type_traits>

#include "chute/errors.hpp"
#include "chute_scenefile/presets.hpp"
#include "chute_scenejson/scene_error.hpp"

namespace chute::scenefile {

namespace {

using google::protobuf::FieldDescriptor;
using google::protobuf::Message;

// The one list of Scene scalars and the members they set, read in both
// directions (apply and to_proto), so the two cannot drift apart. A path
// goes through the Scene's sub-messages; the member's type picks the
// reflection accessor, which checks it against the field's.
template <class Config, class Visit>
void for_each_scalar(Config& c, Visit&& visit) {
  auto& s = c.scene;
  auto& e = s.engine;
  visit("length_x", s.length_x);
  visit("length_y", s.length_y);
  visit("pile_count", s.pile_count);
  visit("tilt_deg", s.tilt_deg);
  visit("seed", s.seed);
  visit("polydispersity", s.polydispersity);
  visit("slab_thickness", s.slab_thickness);
  visit("base_diameter", s.base_diameter);
  visit("base_area_fraction", s.base_area_fraction);
  visit("contact.k_n", e.contact.k_n);
  visit("contact.k_t", e.contact.k_t);
  visit("contact.gamma_n", e.contact.gamma_n);
  visit("contact.gamma_t", e.contact.gamma_t);
  visit("contact.mu", e.contact.mu);
  visit("time_step", e.time_step);
  visit("skin", e.skin);
  visit("max_overlap_fraction", e.max_overlap_fraction);
  visit("max_impact_speed", e.max_impact_speed);
  visit("gravity", e.gravity);
  visit("preparation.settle_time", s.settle_time);
  visit("preparation.relax_time", s.relax_time);
  visit("preparation.settle_damping_factor", s.settle_damping_factor);
  visit("preparation.settle_friction", s.settle_friction);
  visit("preparation.settled_kinetic_energy", s.settled_kinetic_energy);
  visit("preparation.settle_drag", s.settle_drag);
  visit("profile.bin_width", c.profile.bin_width);
  visit("profile.height", c.profile.height);
  visit("profile.window", c.profile.window);
  visit("profile.every", c.profile.every);
  visit("trace_interval", c.trace_interval);
  visit("snapshot_interval", c.snapshot_interval);
  visit("flow_criteria.rest_kinetic_energy", c.flow.rest_kinetic_energy);
  visit("flow_criteria.steady_fluctuation", c.flow.steady_fluctuation);
  visit("flow_criteria.trend", c.flow.trend);
  visit("flow_criteria.avalanche_fluctuation", c.flow.avalanche_fluctuation);
  visit("flow_criteria.still_speed", c.flow.still_speed);
  visit("flow_criteria.still_window", c.flow.still_window);
  visit("checkpoint_interval", c.checkpoint_interval);
  visit("processes", c.processes);
}

// The message that holds the last part of `path`, and that field. A const
// message reads unset sub-messages as their (empty) defaults; a mutable one
// creates them.
template <class Msg, class Base = std::conditional_t<std::is_const_v<Msg>, const Message, Message>>
std::pair<Base*, const FieldDescriptor*> resolve(Msg& message, std::string_view path) {
  Base* m = &message;
  for (;;) {
    const auto dot = path.find('.');
    const FieldDescriptor* f = m->GetDescriptor()->FindFieldByName(std::string(path.substr(0, dot)));
    if (f == nullptr) throw std::logic_error("no field " + std::string(path) + " in " + m->GetTypeName());
    if (dot == std::string_view::npos) return {m, f};
    if constexpr (std::is_const_v<Msg>)
      m = &m->GetReflection()->GetMessage(*m, f);
    else
      m = m->GetReflection()->MutableMessage(m, f);
    path.remove_prefix(dot + 1);
  }
}

void read(const Message& m, const FieldDescriptor* f, double& v) { v = m.GetReflection()->GetDouble(m, f); }
void read(const Message& m, const FieldDescriptor* f, std::int64_t& v) {
  v = m.GetReflection()->GetInt64(m, f);
}
void read(const Message& m, const FieldDescriptor* f, std::uint64_t& v) {
  v = m.GetReflection()->GetUInt64(m, f);
}
void write(Message* m, const FieldDescriptor* f, double v) { m->GetReflection()->SetDouble(m, f, v); }
void write(Message* m, const FieldDescriptor* f, std::int64_t v) { m->GetReflection()->SetInt64(m, f, v); }
void write(Message* m, const FieldDescriptor* f, std::uint64_t v) { m->GetReflection()->SetUInt64(m, f, v); }

BaseKind to_base_kind(v1::Scene::Base base) {
  switch (base) {
    case v1::Scene::SLAB:
      return BaseKind::slab;
    case v1::Scene::MONOLAYER:
      return BaseKind::monolayer;
    case v1::Scene::SPARSE:
      return BaseKind::sparse;
    default:
      throw SceneError("base",
                       "unknown base kind " + std::to_string(base) + " (expected SLAB, MONOLAYER or SPARSE)");
  }
}

// Overrides what `scene` sets. k_t and gamma_t that are not given follow
// k_n and gamma_n with the engine's (the paper's) ratios 2/7 and 1/2.
void apply(const v1::Scene& scene, RunConfig& c) {
  for_each_scalar(c, [&](std::string_view path, auto& member) {
    const auto [m, f] = resolve(scene, path);
    if (m->GetReflection()->HasField(*m, f)) read(*m, f, member);
  });
  if (scene.base() != v1::Scene::BASE_UNSPECIFIED) c.scene.base = to_base_kind(scene.base());
  const v1::Scene::Contact& given = scene.contact();
  const ContactParameters paper;
  ContactParameters& contact = c.scene.engine.contact;
  if (given.has_k_n() && !given.has_k_t()) contact.k_t = given.k_n() * (paper.k_t / paper.k_n);
  if (given.has_gamma_n() && !given.has_gamma_t())
    contact.gamma_t = given.gamma_n() * (paper.gamma_t / paper.gamma_n);
  if (!given.law().empty()) {
    try {
      contact.law = parse_contact_law(given.law());
    } catch (const InputError& e) {
      throw SceneError("contact.law", e.reason());
    }
  }
}

// The accuracy preset's k_n, time step and skin, with the step counts that
// it would otherwise stretch or shrink kept at their length in tau.
void apply_accuracy(const std::string& name, RunConfig& c) {
  try {
    c.accuracy = parse_accuracy(name);
  } catch (const InputError& e) {
    throw SceneError("accuracy", e.reason());
  }
  const double before = c.scene.engine.time_step;
  c.scene.engine = with_accuracy(c.scene.engine, c.accuracy);
  const double ratio = before / c.scene.engine.time_step;
  const auto rescale = [&](std::int64_t steps) {
    return steps == 0 ? 0 : std::max<std::int64_t>(1, std::llround(static_cast<double>(steps) * ratio));
  };
  c.profile.every = rescale(c.profile.every);
  // A whole number of samples per frame, as before.
  c.profile.window = std::max<std::int64_t>(1, std::llround(static_cast<double>(rescale(c.profile.window)) /
                                                            static_cast<double>(c.profile.every))) *
                     c.profile.every;
  c.trace_interval = rescale(c.trace_interval);
  c.checkpoint_interval = rescale(c.checkpoint_interval);
  c.snapshot_interval = rescale(c.snapshot_interval);
}

// The Scene path of a field the engine names in an InputError: the path
// whose last part is that name. The engine calls pile_count "N", and its
// "diameter" check is on 1 - polydispersity.
std::string scene_path(const std::string& engine_field) {
  if (engine_field == "N") return "pile_count";
  if (engine_field == "diameter") return "polydispersity";
  if (engine_field == "law") return "contact.law";
  std::string found = engine_field;
  const RunConfig any;
  for_each_scalar(any, [&](std::string_view path, const auto&) {
    const auto dot = path.rfind('.');
    if (path.substr(dot == std::string_view::npos ? 0 : dot + 1) == engine_field) found = path;
  });
  return found;
}

void require(bool ok, const char* field, const std::string& reason) {
  if (!ok) throw SceneError(field, reason);
}

}  // namespace

void validate(const RunConfig& c) {
  try {
    chute::validate(c.scene);
    chute::validate(c.profile);
    chute::validate(c.flow);
  } catch (const InputError& e) {
    // The engine's field is renamed to the Scene's, the reason kept.
    throw SceneError(scene_path(e.field()), e.reason());
  }
  // What the engine's validate functions leave open.
  const double settled = c.scene.settled_kinetic_energy;
  require(settled > 0.0 && std::isfinite(settled), "preparation.settled_kinetic_energy",
          "must be positive and finite, got " + std::to_string(settled));
  require(c.trace_interval > 0, "trace_interval",
          "must be > 0 steps, got " + std::to_string(c.trace_interval));
  require(c.checkpoint_interval >= 0, "checkpoint_interval",
          "must be >= 0 steps (0: on command only), got " + std::to_string(c.checkpoint_interval));
  require(c.snapshot_interval >= 0, "snapshot_interval",
          "must be >= 0 steps (0: no snapshots), got " + std::to_string(c.snapshot_interval));
  require(
      c.processes >= 1 && c.processes <= kMaxProcesses, "processes",
      "must be 1 to " + std::to_string(kMaxProcesses) + " MPI processes, got " + std::to_string(c.processes));
}

RunConfig to_run_config(const v1::Scene& scene) {
  RunConfig c;
  if (!scene.preset().empty()) apply(preset(scene.preset()), c);
  if (!scene.accuracy().empty()) apply_accuracy(scene.accuracy(), c);
  apply(scene, c);
  validate(c);
  return c;
}

SceneSpec to_scene_spec(const v1::Scene& scene) { return to_run_config(scene).scene; }

v1::Scene to_proto(const RunConfig& c) {
  v1::Scene scene;
  for_each_scalar(c, [&](std::string_view path, const auto& member) {
    const auto [m, f] = resolve(scene, path);
    write(m, f, member);
  });
  scene.set_base(c.scene.base == BaseKind::slab        ? v1::Scene::SLAB
                 : c.scene.base == BaseKind::monolayer ? v1::Scene::MONOLAYER
                                                       : v1::Scene::SPARSE);
  scene.mutable_contact()->set_law(to_string(c.scene.engine.contact.law));
  scene.set_accuracy(to_string(c.accuracy));
  return scene;
}

}  // namespace chute::scenefile
