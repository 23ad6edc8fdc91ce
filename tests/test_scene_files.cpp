// Scene files and presets: the JSON mapping of chute.v1.Scene, its
// conversion to the engine's structs and back, and errors that name the
// field a user has to fix.
#include <google/protobuf/util/message_differencer.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>

#include "chute_scenefile/presets.hpp"
#include "chute_scenefile/run_config.hpp"
#include "chute_scenefile/scene_file.hpp"
#include "chute_scenejson/scene_error.hpp"
#include "chute_scenejson/scene_json.hpp"
#include "test_util.hpp"

namespace {

using namespace chute::scenefile;
using google::protobuf::util::MessageDifferencer;

const std::filesystem::path kExamples =
    std::filesystem::path(__FILE__).parent_path().parent_path() / "examples";

// The field a scene is refused for, or "(accepted)".
std::string refused_field(const std::string& json) {
  try {
    parse_scene_json(json, "test");
  } catch (const SceneError& e) {
    return e.field();
  }
  return "(accepted)";
}

std::string refusal(const std::string& json) {
  try {
    parse_scene_json(json, "test.json");
  } catch (const SceneError& e) {
    return e.what();
  }
  return "(accepted)";
}

// Every field set, none to its default (checkpoint_interval to 0, which a
// proto3 field without presence could not tell from "not given").
const char* kEveryField = R"({
  "length_x": 21.5, "length_y": 11.5, "pile_count": 1234, "tilt_deg": 21.25,
  "seed": "12345678901234567890", "polydispersity": 0.1, "base": "SPARSE", "slab_thickness": 3.5,
  "base_diameter": 1.5, "base_area_fraction": 0.45,
  "contact": {"k_n": 1e5, "k_t": 3e4, "gamma_n": 40, "gamma_t": 15, "mu": 0.4},
  "time_step": 5e-5, "skin": 0.1, "max_overlap_fraction": 0.2, "max_impact_speed": 8, "gravity": 0.5,
  "preparation": {"settle_time": 4, "relax_time": 2, "settle_damping_factor": 5, "settle_friction": 0.3,
                  "settled_kinetic_energy": 2e-5},
  "profile": {"bin_width": 0.25, "height": 40, "window": 5000, "every": 50},
  "trace_interval": 200,
  "flow_criteria": {"rest_kinetic_energy": 2e-4, "steady_fluctuation": 0.05, "trend": 0.2,
                    "avalanche_fluctuation": 0.6},
  "checkpoint_interval": 0,
  "snapshot_interval": 250
})";

TEST(SceneFiles, EveryFieldReachesTheEngineAndRoundTrips) {
  const RunConfig c = parse_scene_json(kEveryField, "every field");
  const chute::SceneSpec& s = c.scene;
  const chute::EngineParameters& e = s.engine;
  EXPECT_EQ(s.length_x, 21.5);
  EXPECT_EQ(s.length_y, 11.5);
  EXPECT_EQ(s.pile_count, 1234);
  EXPECT_EQ(s.tilt_deg, 21.25);
  EXPECT_EQ(s.seed, 12345678901234567890ull);
  EXPECT_EQ(s.polydispersity, 0.1);
  EXPECT_EQ(s.base, chute::BaseKind::sparse);
  EXPECT_EQ(s.slab_thickness, 3.5);
  EXPECT_EQ(s.base_diameter, 1.5);
  EXPECT_EQ(s.base_area_fraction, 0.45);
  EXPECT_EQ(e.contact.k_n, 1e5);
  EXPECT_EQ(e.contact.k_t, 3e4);
  EXPECT_EQ(e.contact.gamma_n, 40.0);
  EXPECT_EQ(e.contact.gamma_t, 15.0);
  EXPECT_EQ(e.contact.mu, 0.4);
  EXPECT_EQ(e.time_step, 5e-5);
  EXPECT_EQ(e.skin, 0.1);
  EXPECT_EQ(e.max_overlap_fraction, 0.2);
  EXPECT_EQ(e.max_impact_speed, 8.0);
  EXPECT_EQ(e.gravity, 0.5);
  EXPECT_EQ(s.settle_time, 4.0);
  EXPECT_EQ(s.relax_time, 2.0);
  EXPECT_EQ(s.settle_damping_factor, 5.0);
  EXPECT_EQ(s.settle_friction, 0.3);
  EXPECT_EQ(s.settled_kinetic_energy, 2e-5);
  EXPECT_EQ(c.profile.bin_width, 0.25);
  EXPECT_EQ(c.profile.height, 40.0);
  EXPECT_EQ(c.profile.window, 5000);
  EXPECT_EQ(c.profile.every, 50);
  EXPECT_EQ(c.trace_interval, 200);
  EXPECT_EQ(c.flow.rest_kinetic_energy, 2e-4);
  EXPECT_EQ(c.flow.steady_fluctuation, 0.05);
  EXPECT_EQ(c.flow.trend, 0.2);
  EXPECT_EQ(c.flow.avalanche_fluctuation, 0.6);
  EXPECT_EQ(c.checkpoint_interval, 0);
  EXPECT_EQ(c.snapshot_interval, 250);

  // Through JSON and back: the same message, so the same config.
  const chute::v1::Scene stored = to_proto(c);
  const std::string json = to_json(stored);
  EXPECT_NE(json.find("\"pile_count\""), std::string::npos) << "proto field names, as errors name them";
  const chute::v1::Scene reread = scene_from_json(json, "round trip");
  EXPECT_TRUE(MessageDifferencer::Equals(stored, reread)) << json;
  EXPECT_TRUE(MessageDifferencer::Equals(stored, to_proto(to_run_config(reread))));
}

// Every field of the schema, nested ones included, is set by to_proto: a
// field added to scene.proto but not to the conversion fails here.
void expect_every_field_set(const google::protobuf::Message& m, const std::string& prefix) {
  const auto* d = m.GetDescriptor();
  const auto* r = m.GetReflection();
  for (int i = 0; i < d->field_count(); ++i) {
    const auto* f = d->field(i);
    const std::string path = prefix + f->name();
    if (path == "preset") continue;  // a complete scene needs none
    if (f->has_presence())
      EXPECT_TRUE(r->HasField(m, f)) << path;
    else if (f->type() == google::protobuf::FieldDescriptor::TYPE_STRING)
      EXPECT_FALSE(r->GetString(m, f).empty()) << path;  // the accuracy preset's and the law's names
    else
      EXPECT_NE(r->GetEnumValue(m, f), 0) << path;  // the base, whose 0 means "not given"
    if (f->type() == google::protobuf::FieldDescriptor::TYPE_MESSAGE)
      expect_every_field_set(r->GetMessage(m, f), path + ".");
  }
}

TEST(SceneFiles, ToProtoSetsEveryField) {
  expect_every_field_set(to_proto(RunConfig{}), "");
  expect_every_field_set(to_proto(parse_scene_json(kEveryField, "every field")), "");
}

TEST(SceneFiles, UnsetFieldsTakeTheEngineDefaults) {
  const RunConfig c = parse_scene_json("{}", "empty");
  EXPECT_TRUE(MessageDifferencer::Equals(to_proto(c), to_proto(RunConfig{})));
  EXPECT_EQ(c.scene.pile_count, chute::SceneSpec{}.pile_count);
  EXPECT_EQ(c.profile.window, chute::ProfileSpec{}.window);
  EXPECT_EQ(c.flow.trend, chute::FlowCriteria{}.trend);
}

TEST(SceneFiles, TangentialConstantsFollowTheNormalOnes) {
  const RunConfig c = parse_scene_json(R"({"contact": {"k_n": 1e5, "gamma_n": 30}})", "test");
  EXPECT_DOUBLE_EQ(c.scene.engine.contact.k_t, 2.0 / 7.0 * 1e5);
  EXPECT_DOUBLE_EQ(c.scene.engine.contact.gamma_t, 15.0);
  const RunConfig given = parse_scene_json(R"({"contact": {"k_n": 1e5, "k_t": 1e4}})", "test");
  EXPECT_EQ(given.scene.engine.contact.k_t, 1e4);
}

TEST(SceneFiles, PresetsAreThePapersScenes) {
  const chute::SceneSpec a = to_scene_spec(preset("standard"));
  EXPECT_EQ(a.length_x, 20.0);
  EXPECT_EQ(a.length_y, 10.0);
  EXPECT_EQ(a.pile_count, 6000);
  EXPECT_EQ(a.tilt_deg, 24.0);
  EXPECT_EQ(a.base, chute::BaseKind::slab);

  const RunConfig initiation = to_run_config(preset("initiation"));
  EXPECT_EQ(initiation.scene.length_x, 200.0);
  EXPECT_EQ(initiation.scene.length_y, 10.0);
  EXPECT_EQ(initiation.scene.tilt_deg, 0.0);
  // h = pi N / (6 A phi) with phi = 0.60: about 50 d.
  const double h =
      std::numbers::pi * static_cast<double>(initiation.scene.pile_count) / (6.0 * 2000.0 * 0.60);
  EXPECT_NEAR(h, 50.0, 0.01);

  const RunConfig cessation = to_run_config(preset("cessation"));
  EXPECT_EQ(cessation.scene.pile_count, initiation.scene.pile_count);
  EXPECT_EQ(cessation.scene.tilt_deg, 24.0);
  // The standard chute on the sparse base of the base study.
  const chute::SceneSpec s2003 = to_scene_spec(preset("silbert2003"));
  EXPECT_EQ(s2003.base, chute::BaseKind::sparse);
  EXPECT_EQ(s2003.base_area_fraction, 0.5);
  EXPECT_EQ(s2003.base_diameter, 1.0);
  EXPECT_EQ(s2003.pile_count, a.pile_count);
  EXPECT_EQ(s2003.tilt_deg, a.tilt_deg);
  EXPECT_EQ(preset_names(), (std::vector<std::string>{"standard", "initiation", "cessation", "silbert2003"}));
}

TEST(SceneFiles, OverridesApplyOnTopOfThePreset) {
  const RunConfig c =
      parse_scene_json(R"({"preset": "initiation", "pile_count": 2000, "tilt_deg": 5})", "test");
  EXPECT_EQ(c.scene.length_x, 200.0);
  EXPECT_EQ(c.scene.pile_count, 2000);
  EXPECT_EQ(c.scene.tilt_deg, 5.0);
  EXPECT_EQ(c.profile.window, 2500);  // the preset's, not overridden
  EXPECT_EQ(refused_field(R"({"preset": "chute_b"})"), "preset");
}

TEST(SceneFiles, AnAccuracyPresetSetsTheStepStiffnessAndSkinAndKeepsIntervalsInTau) {
  const RunConfig paper = parse_scene_json("{}", "paper");
  EXPECT_EQ(paper.accuracy, chute::Accuracy::paper);
  const RunConfig named = parse_scene_json(R"({"accuracy": "paper"})", "paper");
  EXPECT_TRUE(MessageDifferencer::Equals(to_proto(paper), to_proto(named)));

  const RunConfig fast = parse_scene_json(R"({"accuracy": "fast", "preset": "initiation"})", "fast");
  const chute::EngineParameters expected =
      chute::with_accuracy(chute::EngineParameters{}, chute::Accuracy::fast);
  EXPECT_EQ(fast.accuracy, chute::Accuracy::fast);
  EXPECT_EQ(fast.scene.engine.time_step, expected.time_step);
  EXPECT_EQ(fast.scene.engine.contact.k_n, expected.contact.k_n);
  EXPECT_EQ(fast.scene.engine.contact.gamma_n, expected.contact.gamma_n);
  EXPECT_EQ(fast.scene.engine.skin, expected.skin);
  // The step counts keep their length in tau: the initiation preset's
  // 0.25-tau frames, samples every 0.01 tau, traces and checkpoints.
  const double dt = fast.scene.engine.time_step;
  EXPECT_NEAR(static_cast<double>(fast.profile.window) * dt, 0.25, 0.01);
  EXPECT_EQ(fast.profile.window % fast.profile.every, 0);
  EXPECT_NEAR(static_cast<double>(fast.profile.every) * dt, 0.01, 0.5 * dt);
  EXPECT_NEAR(static_cast<double>(fast.trace_interval) * dt, 0.01, 0.5 * dt);
  EXPECT_NEAR(static_cast<double>(fast.checkpoint_interval) * dt, 10.0, 0.5 * dt);

  // Fields given explicitly override the preset, and the name is kept.
  const RunConfig mixed = parse_scene_json(
      R"({"accuracy": "balanced", "time_step": 2e-4, "profile": {"window": 3000}})", "mixed");
  EXPECT_EQ(mixed.accuracy, chute::Accuracy::balanced);
  EXPECT_EQ(mixed.scene.engine.time_step, 2e-4);
  EXPECT_EQ(mixed.profile.window, 3000);
  EXPECT_EQ(mixed.scene.engine.skin, chute::with_accuracy({}, chute::Accuracy::balanced).skin);
  // The stored scene says how the run was made, and reads back the same.
  const chute::v1::Scene stored = to_proto(mixed);
  EXPECT_EQ(stored.accuracy(), "balanced");
  EXPECT_EQ(stored.time_step(), 2e-4);
  EXPECT_TRUE(MessageDifferencer::Equals(stored, to_proto(to_run_config(stored))));

  EXPECT_EQ(refused_field(R"({"accuracy": "sloppy"})"), "accuracy");
  EXPECT_NE(refusal(R"({"accuracy": "sloppy"})").find("paper, balanced or fast"), std::string::npos);
}

TEST(SceneFiles, TheContactLawIsChosenByNameAndStored) {
  EXPECT_EQ(parse_scene_json("{}", "default").scene.engine.contact.law, chute::ContactLaw::hertz);
  const RunConfig linear =
      parse_scene_json(R"({"contact": {"law": "linear", "mu": 0.0}, "accuracy": "paper"})", "linear");
  EXPECT_EQ(linear.scene.engine.contact.law, chute::ContactLaw::linear);
  EXPECT_EQ(linear.scene.engine.contact.mu, 0.0);
  const chute::v1::Scene stored = to_proto(linear);
  EXPECT_EQ(stored.contact().law(), "linear");
  EXPECT_TRUE(MessageDifferencer::Equals(stored, to_proto(to_run_config(stored))));
  EXPECT_EQ(to_proto(parse_scene_json("{}", "default")).contact().law(), "hertz");
  EXPECT_EQ(refused_field(R"({"contact": {"law": "hooke"}})"), "contact.law");
  EXPECT_NE(refusal(R"({"contact": {"law": "hooke"}})").find("hertz or linear"), std::string::npos);
}

TEST(SceneFiles, UnknownFieldsAreRefusedByName) {
  EXPECT_NE(refusal(R"({"tilt_dge": 24})").find("tilt_dge"), std::string::npos);
  EXPECT_NE(refusal(R"({"contact": {"mu": 0.5, "muu": 1}})").find("muu"), std::string::npos);
  EXPECT_NE(refusal(R"({"base": "SLABS"})").find("SLABS"), std::string::npos);
}

TEST(SceneFiles, OutOfRangeValuesNameTheSceneField) {
  const std::pair<const char*, const char*> cases[] = {
      {R"({"tilt_deg": 120})", "tilt_deg"},
      {R"({"pile_count": -5})", "pile_count"},
      {R"({"time_step": 1})", "time_step"},
      {R"({"contact": {"mu": -0.1}})", "contact.mu"},
      {R"({"contact": {"k_n": 0}})", "contact.k_n"},
      {R"({"length_x": 2})", "length_x"},
      {R"({"preparation": {"settle_friction": -1}})", "preparation.settle_friction"},
      {R"({"preparation": {"settled_kinetic_energy": 0}})", "preparation.settled_kinetic_energy"},
      {R"({"profile": {"window": 150}})", "profile.window"},
      {R"({"profile": {"bin_width": 0}})", "profile.bin_width"},
      {R"({"flow_criteria": {"trend": -1}})", "flow_criteria.trend"},
      {R"({"trace_interval": 0})", "trace_interval"},
      {R"({"checkpoint_interval": -1})", "checkpoint_interval"},
      {R"({"snapshot_interval": -1})", "snapshot_interval"},
      {R"({"base": 7})", "base"},
  };
  for (const auto& [json, field] : cases) EXPECT_EQ(refused_field(json), field) << json;
  const std::string why = refusal(R"({"tilt_deg": 120})");
  EXPECT_NE(why.find("test.json: tilt_deg: "), std::string::npos) << why;
}

TEST(SceneFiles, MalformedJsonSaysWhere) {
  EXPECT_EQ(refused_field(R"({"tilt_deg": 24,,})"), "");
  const std::string why = refusal(R"({"tilt_deg": 24,,})");
  EXPECT_NE(why.find("test.json"), std::string::npos) << why;
  EXPECT_NE(why.find("^"), std::string::npos) << "protobuf marks the position: " << why;
  EXPECT_NE(refusal(R"({"pile_count": 1.5})").find("pile_count"), std::string::npos);
}

// The engine's refusals come back renamed to the Scene's field, as
// SceneErrors (which the client can catch without the engine).
TEST(SceneFiles, EngineRefusalsComeBackAsSceneErrors) {
  try {
    (void)parse_scene_json(R"({"pile_count": -3})", "test");
    FAIL() << "a negative pile count was accepted";
  } catch (const SceneError& e) {
    EXPECT_EQ(e.field(), "pile_count");
    EXPECT_EQ(e.source(), "test");
  }
}

TEST(SceneFiles, ExampleFilesLoad) {
  const RunConfig standard = load_scene_file((kExamples / "scenes/standard_24deg.json").string());
  EXPECT_EQ(standard.scene.length_x, 20.0);
  EXPECT_EQ(standard.scene.pile_count, 6000);
  EXPECT_EQ(standard.scene.tilt_deg, 24.0);
  const RunConfig cessation = load_scene_file((kExamples / "scenes/cessation_24deg.json").string());
  EXPECT_EQ(cessation.scene.length_x, 200.0);
  EXPECT_EQ(cessation.scene.tilt_deg, 24.0);
  EXPECT_EQ(cessation.profile.bin_width, 1.0);
  EXPECT_EQ(cessation.profile.window, 100000);
}

class SceneFileIo : public chute::testing::TempDirTest {};

TEST_F(SceneFileIo, StoredSceneReloads) {
  const RunConfig c = parse_scene_json(kEveryField, "every field");
  std::ofstream(file("scene.json")) << to_json(to_proto(c));
  EXPECT_TRUE(MessageDifferencer::Equals(to_proto(load_scene_file(file("scene.json"))), to_proto(c)));
  const std::string missing = file("absent.json");
  try {
    load_scene_file(missing);
    ADD_FAILURE() << "a missing file loaded";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find(missing), std::string::npos) << e.what();
  }
}

}  // namespace
