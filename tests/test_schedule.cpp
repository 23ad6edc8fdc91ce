// Campaign building blocks against the real chuted: commands at an exact
// step (applied there, refused when past, kept across kill -9 between
// acknowledgement and application), holds, runs forked from saved states
// (bit for bit against the source continued), and the run queue (K at
// once, order kept across a restart).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <set>

#include "chute/simulation.hpp"
#include "chute/state_checksum.hpp"
#include "chute_eventlog/event_log.hpp"
#include "chute_io/checkpoint.hpp"
#include "chute_io/lammps_data.hpp"
#include "test_server_util.hpp"
#include "test_util.hpp"

using namespace server_test;

namespace {

class Schedule : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = temp_dir("chute-schedule");
    std::tie(commands_, stream_) = free_endpoints();
  }
  void TearDown() override {
    client_.reset();
    server_.reset();
    std::filesystem::remove_all(dir_);
  }
  void start_server(const std::vector<std::string>& extra = {}) {
    client_.reset();
    server_.emplace(commands_, stream_, runs_dir(), extra);
    client_.emplace(ctx_, commands_);
  }
  std::string runs_dir() const { return (dir_ / "runs").string(); }
  std::filesystem::path run_path(const std::string& run) const { return dir_ / "runs" / run; }

  v1::Reply call(v1::Request r) { return client_->request(std::move(r), ++next_id_); }
  v1::Reply call_ok(v1::Request r) {
    v1::Reply reply = call(std::move(r));
    EXPECT_TRUE(reply.ok()) << reply.error().field() << ": " << reply.error().reason();
    return reply;
  }
  std::string start(v1::Request r) {
    const v1::Reply reply = call_ok(std::move(r));
    return reply.runs_size() > 0 ? reply.runs(0).run_id() : "";
  }
  // A tiny run held at its first step.
  std::string start_held(std::optional<double> run_time = std::nullopt) {
    v1::Request r = start_request(tiny_scene(), run_time);
    r.mutable_start_run()->set_hold_at_start(true);
    return start(r);
  }
  v1::RunInfo info(const std::string& run) {
    v1::Request r;
    r.mutable_status()->set_run_id(run);
    const v1::Reply reply = call(r);
    return reply.runs_size() > 0 ? reply.runs(0) : v1::RunInfo{};
  }
  bool held_at(const std::string& run, std::int64_t step, std::chrono::milliseconds timeout = 120000ms) {
    return eventually(
        [&] {
          const v1::RunInfo i = info(run);
          return i.held() && i.step() == step;
        },
        timeout);
  }
  // Held where a Hold waiting for a flow state found it (the wait is over).
  bool held_at_flow_state(const std::string& run) {
    return eventually(
        [&] {
          const v1::RunInfo i = info(run);
          return i.held() && i.hold_until_flow_state() == v1::FLOW_STATE_UNSPECIFIED;
        },
        120000ms);
  }
  bool finished(const std::string& run, std::chrono::milliseconds timeout = 120000ms) {
    return eventually([&] { return std::filesystem::exists(run_path(run) / "finished"); }, timeout);
  }

  static v1::Request at(v1::Request r, std::int64_t step) {
    r.set_at_step(step);
    return r;
  }
  static v1::Request hold(const std::string& run, std::optional<std::int64_t> step,
                          v1::FlowState until = v1::FLOW_STATE_UNSPECIFIED) {
    v1::Request r;
    r.mutable_hold()->set_run_id(run);
    if (step) r.mutable_hold()->set_step(*step);
    r.mutable_hold()->set_until_flow_state(until);
    return r;
  }
  static v1::Request stop(const std::string& run) {
    v1::Request r;
    r.mutable_stop()->set_run_id(run);
    return r;
  }
  static v1::Request checkpoint(const std::string& run) {
    v1::Request r;
    r.mutable_checkpoint()->set_run_id(run);
    return r;
  }
  std::string final_checksum(const std::string& run) {
    return chute::state_checksum_hex(chute_io::read_checkpoint((run_path(run) / "final.h5").string()).state);
  }
  std::vector<v1::EventRecord> log_of(const std::string& run) {
    return chute::eventlog::read_event_log((run_path(run) / "events.log").string()).records;
  }

  zmq::context_t ctx_;
  std::filesystem::path dir_;
  std::string commands_, stream_;
  std::optional<Chuted> server_;
  std::optional<Client> client_;
  std::uint64_t next_id_ = 0;
};

TEST_F(Schedule, ACommandAppliesAtItsStepAndAPastStepIsRefused) {
  start_server();
  const std::string run = start_held();
  ASSERT_FALSE(run.empty());
  Subscriber commands(ctx_, stream_, run + "/command");
  std::this_thread::sleep_for(200ms);  // the subscription reaches the server

  EXPECT_EQ(call_ok(at(tilt_request(run, 27.0), 1000)).effective_step(), 1000);
  v1::Request by_time = tilt_request(run, 26.0);
  by_time.set_at_time(0.15);  // dt = 1e-4: step 1500
  EXPECT_EQ(call_ok(by_time).effective_step(), 1500);
  EXPECT_EQ(call_ok(hold(run, 2000)).effective_step(), 0);
  ASSERT_TRUE(held_at(run, 2000));

  // Applied exactly there: the stream's applied command carries the step
  // the run was at, and the tilt is the last one.
  std::set<std::int64_t> applied_at;
  for (const auto& r : commands.seen)
    if (r.message.applied_command().command().has_set_tilt()) applied_at.insert(r.message.header().step());
  commands.wait_for(
      [&](const Received& r) {
        if (r.message.applied_command().command().has_set_tilt())
          applied_at.insert(r.message.header().step());
        return applied_at.size() >= 2;
      },
      5000ms);
  EXPECT_EQ(applied_at, (std::set<std::int64_t>{1000, 1500}));
  EXPECT_DOUBLE_EQ(info(run).tilt_deg(), 26.0);

  // Logged with the step at which they apply, before they applied.
  std::vector<std::int64_t> logged;
  for (const auto& r : log_of(run))
    if (r.command().has_set_tilt()) logged.push_back(r.step());
  EXPECT_EQ(logged, (std::vector<std::int64_t>{1000, 1500}));

  // A step the run has passed: refused, with the run's step, and not logged.
  const v1::Reply past = call(at(tilt_request(run, 20.0), 1999));
  EXPECT_FALSE(past.ok());
  EXPECT_EQ(past.error().field(), "at_step");
  EXPECT_NE(past.error().reason().find("the run is at step 2000"), std::string::npos)
      << past.error().reason();
  v1::Request past_time = tilt_request(run, 20.0);
  past_time.set_at_time(0.1);
  EXPECT_EQ(call(past_time).error().field(), "at_time");
  EXPECT_EQ(log_of(run).size(), 4u);  // StartRun, two tilts, the hold
  // At the present step: applied at once.
  EXPECT_EQ(call_ok(at(tilt_request(run, 25.0), 2000)).effective_step(), 2000);
  EXPECT_TRUE(eventually([&] { return info(run).tilt_deg() == 25.0; }, 5000ms));

  // Scheduling is for commands to a run only; a hold before its own step is refused.
  v1::Request status;
  status.mutable_status();
  status.set_at_step(10);
  EXPECT_EQ(call(status).error().field(), "at_step");
  EXPECT_EQ(call(at(hold(run, 2100), 2500)).error().field(), "hold.step");
}

// A hold with a step and a flow state holds at whichever comes first.
TEST_F(Schedule, AHoldWithAStepAndAFlowStateHoldsAtWhicheverComesFirst) {
  start_server();
  v1::Request r = start_request(tiny_scene());
  r.mutable_start_run()->mutable_scene()->set_tilt_deg(10.0);  // comes to rest
  r.mutable_start_run()->set_hold_at_start(true);
  const std::string limited = start(r);
  // The step first: held there, still waiting for the state.
  call_ok(at(hold(limited, 200, v1::FLOW_STATE_AT_REST), 0));
  ASSERT_TRUE(held_at(limited, 200));
  const v1::RunInfo at_limit = info(limited);
  EXPECT_EQ(at_limit.hold_step(), 200);
  EXPECT_EQ(at_limit.hold_until_flow_state(), v1::FLOW_STATE_AT_REST);
  EXPECT_NE(at_limit.flow_state(), v1::FLOW_STATE_AT_REST);
  call_ok(at(stop(limited), 200));
  // The state first: held at the classification that found it, as without a step.
  const std::string found = start(r);
  call_ok(at(hold(found, 10'000'000, v1::FLOW_STATE_AT_REST), 0));
  ASSERT_TRUE(held_at_flow_state(found));
  const v1::RunInfo held = info(found);
  EXPECT_EQ(held.flow_state(), v1::FLOW_STATE_AT_REST);
  EXPECT_GT(held.step(), 200);
  EXPECT_LT(held.step(), 10'000'000);
  EXPECT_EQ(held.hold_step(), held.step());
  const auto records = log_of(found);
  ASSERT_FALSE(records.empty());
  EXPECT_EQ(records.back().command().request_id(), 0u);
  EXPECT_EQ(records.back().command().hold().reached_flow_state(), v1::FLOW_STATE_AT_REST);
}

// At rest is also still (docs/measures.md): with a rest level no kinetic
// energy reaches, a pile that stops is found at rest by its mean v_x over
// the still window; with a still speed nothing reaches either, it is not.
TEST_F(Schedule, AStillPileIsAtRestWhateverItsKineticEnergy) {
  start_server();
  v1::Request r = start_request(tiny_scene());
  v1::Scene& scene = *r.mutable_start_run()->mutable_scene();
  scene.set_tilt_deg(10.0);  // comes to rest
  scene.mutable_flow_criteria()->set_rest_kinetic_energy(1e-30);
  scene.mutable_flow_criteria()->set_still_window(1.0);
  r.mutable_start_run()->set_hold_at_start(true);
  const std::string still = start(r);
  call_ok(at(hold(still, 2'000'000, v1::FLOW_STATE_AT_REST), 0));
  ASSERT_TRUE(held_at_flow_state(still));
  const v1::RunInfo held = info(still);
  EXPECT_EQ(held.flow_state(), v1::FLOW_STATE_AT_REST);
  EXPECT_LT(held.step(), 2'000'000);
  // The still window must have filled first: 1 tau of trace samples.
  EXPECT_GE(static_cast<double>(held.step()) * held.scene().time_step(), 1.0);
  call_ok(at(stop(still), held.step()));
  // Nothing is still below 1e-30 sqrt(g d): held at the limit instead.
  scene.mutable_flow_criteria()->set_still_speed(1e-30);
  const std::string never = start(r);
  const std::int64_t limit = held.step() + 5000;
  call_ok(at(hold(never, limit, v1::FLOW_STATE_AT_REST), 0));
  ASSERT_TRUE(held_at(never, limit));
  EXPECT_NE(info(never).flow_state(), v1::FLOW_STATE_AT_REST);
}

TEST_F(Schedule, AHoldUntilAFlowStateHoldsAtTheClassificationAndLogsItsStep) {
  start_server();
  v1::Request r = start_request(tiny_scene());
  r.mutable_start_run()->mutable_scene()->set_tilt_deg(10.0);  // comes to rest
  r.mutable_start_run()->set_hold_at_start(true);
  const std::string run = start(r);
  call_ok(at(hold(run, std::nullopt, v1::FLOW_STATE_AT_REST), 0));
  ASSERT_TRUE(held_at_flow_state(run));
  const v1::RunInfo held = info(run);
  EXPECT_EQ(held.flow_state(), v1::FLOW_STATE_AT_REST);
  EXPECT_GT(held.step(), 0);
  EXPECT_EQ(held.step() % 100, 0) << "not at a trace sample (every 100 steps)";
  EXPECT_EQ(held.hold_step(), held.step());
  // It says over which windows it judged: the profile window's trace samples
  // (500 steps), and a long window of whole short ones.
  EXPECT_NEAR(held.flow_window_tau(), 500 * held.scene().time_step(), 1e-12);
  const double windows = held.flow_trend_window_tau() / held.flow_window_tau();
  EXPECT_NEAR(windows, std::round(windows), 1e-9);
  EXPECT_TRUE(windows == 0.0 || windows >= 3.0) << windows;
  // The server logged the step as a Hold of its own.
  const auto records = log_of(run);
  ASSERT_FALSE(records.empty());
  EXPECT_TRUE(records.back().command().has_hold());
  EXPECT_EQ(records.back().command().request_id(), 0u);
  EXPECT_EQ(records.back().command().hold().step(), held.step());
}

TEST_F(Schedule, AScheduledCommandSurvivesKill9BetweenAcknowledgementAndApplication) {
  // Reference: the same commands on a server that is never killed.
  start_server();
  const std::string reference = start_held();
  call_ok(at(tilt_request(reference, 30.0), 1200));
  call_ok(at(stop(reference), 2500));
  call_ok(hold(reference, std::nullopt));
  ASSERT_TRUE(finished(reference));

  const std::string run = start_held();
  ASSERT_TRUE(held_at(run, 0));
  call_ok(at(tilt_request(run, 30.0), 1200));  // acknowledged, not applied: the run is held at 0
  call_ok(at(stop(run), 2500));
  server_->kill(SIGKILL);
  start_server();
  // The restarted run is held at 0 again (its StartRun says so) and holds the
  // acknowledged commands; released, it applies them at their steps.
  ASSERT_TRUE(held_at(run, 0));
  call_ok(hold(run, std::nullopt));
  ASSERT_TRUE(finished(run));
  EXPECT_EQ(chute_io::read_checkpoint((run_path(run) / "final.h5").string()).state.step, 2500);
  EXPECT_EQ(final_checksum(run), final_checksum(reference));
}

TEST_F(Schedule, AForkReproducesItsSourceBitForBit) {
  start_server();
  // The source: held at 1000, checkpointed there, then tilted and stopped.
  const std::string source = start_held();
  call_ok(hold(source, 1000));
  ASSERT_TRUE(held_at(source, 1000));
  call_ok(checkpoint(source));
  ASSERT_TRUE(std::filesystem::exists(run_path(source) / "checkpoint-1000.h5"));
  call_ok(at(tilt_request(source, 29.0), 1000));
  call_ok(at(stop(source), 3000));
  call_ok(hold(source, std::nullopt));
  ASSERT_TRUE(finished(source));

  // The fork from step 1000 with the same commands.
  v1::Request f;
  f.mutable_start_run()->mutable_fork()->set_run_id(source);
  f.mutable_start_run()->mutable_fork()->set_at_step(1999);  // the latest at or before: 1000
  f.mutable_start_run()->set_hold_at_start(true);
  const v1::Reply reply = call_ok(f);
  ASSERT_EQ(reply.runs_size(), 1);
  const std::string fork = reply.runs(0).run_id();
  EXPECT_EQ(reply.runs(0).step(), 1000);
  EXPECT_EQ(reply.runs(0).origin().run_id(), source);
  call_ok(at(tilt_request(fork, 29.0), 1000));
  call_ok(at(stop(fork), 3000));
  call_ok(hold(fork, std::nullopt));
  ASSERT_TRUE(finished(fork));
  EXPECT_EQ(final_checksum(fork), final_checksum(source));

  // Its log names the origin: run, step and the state's checksum.
  const auto records = log_of(fork);
  ASSERT_FALSE(records.empty());
  const v1::RunOrigin& origin = records.front().origin();
  EXPECT_EQ(origin.run_id(), source);
  EXPECT_EQ(origin.step(), 1000);
  EXPECT_EQ(origin.state_checksum(),
            chute::state_checksum_hex(
                chute_io::read_checkpoint((run_path(source) / "checkpoint-1000.h5").string()).state));

  // What a fork may not change, and what it cannot start from.
  v1::Request bad = f;
  bad.mutable_start_run()->mutable_scene()->set_pile_count(301);
  EXPECT_EQ(call(bad).error().field(), "start_run.scene.pile_count");
  bad = f;
  bad.mutable_start_run()->mutable_fork()->set_at_step(999);
  EXPECT_EQ(call(bad).error().field(), "start_run.fork.at_step");
  bad = f;
  bad.mutable_start_run()->mutable_fork()->set_run_id("run-99");
  EXPECT_EQ(call(bad).error().field(), "start_run.fork.run_id");
  bad = f;
  bad.mutable_start_run()->mutable_scene()->set_preset("standard");
  EXPECT_EQ(call(bad).error().field(), "start_run.scene.preset");
}

// A fork in another time step (the paper's setting from a state reached at
// `fast`, say) goes on at its state's time: its steps count in its own time
// step, and it is the engine continued from that state at the new step. A
// time step that does not make a whole number of steps of the state's time
// is refused by name.
TEST_F(Schedule, AForkInAnotherTimeStepGoesOnAtItsStatesTime) {
  start_server({"--max-runs", "3"});
  const std::string source = start_held();
  call_ok(hold(source, 1000));
  ASSERT_TRUE(held_at(source, 1000));
  call_ok(checkpoint(source));  // t = 0.1 tau at dt = 1e-4
  const auto saved = chute_io::read_checkpoint((run_path(source) / "checkpoint-1000.h5").string());

  v1::Request f;
  f.mutable_start_run()->mutable_fork()->set_run_id(source);
  f.mutable_start_run()->mutable_fork()->set_at_step(1000);
  f.mutable_start_run()->set_hold_at_start(true);
  f.mutable_start_run()->mutable_scene()->set_time_step(5e-5);
  const v1::Reply reply = call_ok(f);
  ASSERT_EQ(reply.runs_size(), 1);
  const std::string fork = reply.runs(0).run_id();
  EXPECT_EQ(reply.runs(0).step(), 2000);
  EXPECT_NEAR(reply.runs(0).time(), 0.1, 1e-12);
  EXPECT_EQ(reply.runs(0).origin().step(), 2000);
  call_ok(hold(fork, 2100));
  ASSERT_TRUE(held_at(fork, 2100));
  EXPECT_NEAR(info(fork).time(), 0.105, 1e-12);
  call_ok(checkpoint(fork));

  // The engine alone: the source's state, renumbered, 100 steps of 5e-5.
  chute::SimulationState state = saved.state;
  state.parameters.time_step = 5e-5;
  state.step = 2000;
  chute::Simulation reference = chute::Simulation::restore(std::move(state));
  reference.run(100);
  const auto forked = chute_io::read_checkpoint((run_path(fork) / "checkpoint-2100.h5").string());
  EXPECT_EQ(chute::testing::difference_by_id(forked.state.particles, reference.particles()), "");

  v1::Request bad = f;
  bad.mutable_start_run()->mutable_scene()->set_time_step(3e-5);  // 0.1 tau is 3333.3 steps
  const v1::Reply refused = call(bad);
  EXPECT_FALSE(refused.ok());
  EXPECT_EQ(refused.error().field(), "start_run.scene.time_step");
  EXPECT_NE(refused.error().reason().find("not a whole number of steps"), std::string::npos)
      << refused.error().reason();
}

TEST_F(Schedule, ARunStartsFromACheckpointFileOrALammpsDataFile) {
  start_server({"--max-runs", "4"});
  const std::string source = start_held();
  call_ok(hold(source, 800));
  ASSERT_TRUE(held_at(source, 800));
  call_ok(checkpoint(source));
  const std::string saved = (run_path(source) / "checkpoint-800.h5").string();
  ASSERT_TRUE(std::filesystem::exists(saved));

  // A checkpoint file made by chuted holds its scene: the same as a fork.
  v1::Request from_file;
  from_file.mutable_start_run()->set_checkpoint_file(saved);
  from_file.mutable_start_run()->set_run_time(0.02);
  v1::Request fork;
  fork.mutable_start_run()->mutable_fork()->set_run_id(source);
  fork.mutable_start_run()->mutable_fork()->set_at_step(800);
  fork.mutable_start_run()->set_run_time(0.02);
  const v1::Reply file_reply = call_ok(from_file);
  const v1::Reply fork_reply = call_ok(fork);
  ASSERT_EQ(file_reply.runs_size(), 1);
  ASSERT_EQ(fork_reply.runs_size(), 1);
  const std::string by_file = file_reply.runs(0).run_id(), by_fork = fork_reply.runs(0).run_id();
  EXPECT_EQ(file_reply.runs(0).origin().file(), std::filesystem::absolute(saved).string());
  EXPECT_EQ(file_reply.runs(0).origin().step(), 800);
  EXPECT_EQ(file_reply.runs(0).origin().state_checksum(), fork_reply.runs(0).origin().state_checksum());
  ASSERT_TRUE(finished(by_file));
  ASSERT_TRUE(finished(by_fork));
  EXPECT_EQ(final_checksum(by_file), final_checksum(by_fork));

  // A LAMMPS data file: particles and box from the file, no contact history.
  const auto state = chute_io::read_checkpoint(saved).state;
  const std::string data = (dir_ / "state.data").string();
  chute_io::write_lammps_data(data, state.particles, state.box, "from a test");
  v1::Request from_data = start_request(tiny_scene(), 0.02);
  from_data.mutable_start_run()->mutable_scene()->clear_pile_count();
  from_data.mutable_start_run()->mutable_scene()->clear_length_x();
  from_data.mutable_start_run()->mutable_scene()->clear_length_y();
  from_data.mutable_start_run()->set_lammps_data_file(data);
  const v1::Reply data_reply = call_ok(from_data);
  ASSERT_EQ(data_reply.runs_size(), 1);
  EXPECT_EQ(data_reply.runs(0).scene().pile_count(), 300);
  EXPECT_DOUBLE_EQ(data_reply.runs(0).scene().length_x(), 8.0);
  EXPECT_EQ(data_reply.runs(0).origin().step(), 0);
  const std::string by_data = data_reply.runs(0).run_id();
  ASSERT_TRUE(finished(by_data));
  EXPECT_EQ(chute_io::read_checkpoint((run_path(by_data) / "final.h5").string()).state.step, 200);

  // What a saved state fixes is refused by name; a missing file names itself.
  v1::Request bad = from_data;
  bad.mutable_start_run()->mutable_scene()->set_pile_count(299);
  EXPECT_EQ(call(bad).error().field(), "start_run.scene.pile_count");
  bad = from_data;
  bad.mutable_start_run()->mutable_scene()->set_length_x(9.0);
  EXPECT_EQ(call(bad).error().field(), "start_run.scene.length_x");
  bad = from_data;
  bad.mutable_start_run()->set_lammps_data_file((dir_ / "missing.data").string());
  EXPECT_EQ(call(bad).error().field(), "start_run.lammps_data_file");
  bad = from_file;
  bad.mutable_start_run()->set_checkpoint_file(data);  // not HDF5
  EXPECT_EQ(call(bad).error().field(), "start_run.checkpoint_file");
  bad = from_file;
  bad.mutable_start_run()->mutable_scene()->set_base(v1::Scene::SLAB);
  EXPECT_EQ(call(bad).error().field(), "start_run.scene.base");
}

TEST_F(Schedule, CessationBranchesForkFromOneState) {
  start_server({"--max-runs", "4"});  // the held source keeps a slot
  const std::string source = start_held();
  call_ok(hold(source, 500));
  ASSERT_TRUE(held_at(source, 500));
  for (const double theta : {18.0, 20.0, 22.0}) {
    v1::Request f;
    f.mutable_start_run()->mutable_fork()->set_run_id(source);
    f.mutable_start_run()->mutable_scene()->set_tilt_deg(theta);
    f.mutable_start_run()->set_run_time(0.05);
    call_ok(checkpoint(source));  // as chutectl start --from does for a live source
    const v1::Reply reply = call_ok(f);
    ASSERT_EQ(reply.runs_size(), 1);
    const std::string branch = reply.runs(0).run_id();
    ASSERT_TRUE(finished(branch));
    const auto final_state = chute_io::read_checkpoint((run_path(branch) / "final.h5").string()).state;
    EXPECT_EQ(final_state.step, 1000) << "500 steps after the fork's step 500";
    EXPECT_DOUBLE_EQ(final_state.tilt_deg, theta);
    EXPECT_EQ(log_of(branch).front().origin().step(), 500);
  }
}

TEST_F(Schedule, TheQueueRunsKAtOnceAndKeepsItsOrderAcrossARestart) {
  start_server({"--max-runs", "1"});
  const std::string first = start_held(), second = start_held(), third = start_held();
  EXPECT_TRUE(held_at(first, 0));
  EXPECT_EQ(info(second).phase(), v1::RUN_PHASE_QUEUED);
  EXPECT_EQ(info(second).queue_position(), 1);
  EXPECT_EQ(info(third).queue_position(), 2);
  // A command to a queued run waits in its queue; a stop ends it unstarted.
  call_ok(at(tilt_request(third, 27.0), 0));
  call_ok(stop(second));
  EXPECT_EQ(info(second).phase(), v1::RUN_PHASE_STOPPED);
  EXPECT_EQ(info(third).queue_position(), 1);

  server_->kill(SIGKILL);
  start_server({"--max-runs", "1"});
  EXPECT_TRUE(held_at(first, 0));
  EXPECT_EQ(info(third).phase(), v1::RUN_PHASE_QUEUED);
  EXPECT_EQ(info(third).queue_position(), 1);
  // The slot frees: the next in line starts, with the command it was given.
  call_ok(stop(first));
  ASSERT_TRUE(held_at(third, 0));
  // Its logged commands apply at its first step, once it is prepared.
  EXPECT_TRUE(eventually([&] { return info(third).tilt_deg() == 27.0; }, 10000ms)) << info(third).tilt_deg();
}

TEST_F(Schedule, AResumedQueuedRunTakesCommandsFromItsCheckpointStep) {
  start_server({"--max-runs", "2"});
  const std::string first = start_held(), second = start_held();
  call_ok(hold(second, 1000));
  ASSERT_TRUE(held_at(second, 1000));
  call_ok(checkpoint(second));  // checkpoint.h5 at step 1000
  server_->kill(SIGKILL);
  start_server({"--max-runs", "1"});
  EXPECT_TRUE(held_at(first, 0));
  const v1::RunInfo queued = info(second);
  EXPECT_EQ(queued.phase(), v1::RUN_PHASE_QUEUED);
  EXPECT_EQ(queued.step(), 1000) << "a queued run goes on from its checkpoint";
  // Before its checkpoint: past. At once: at the checkpoint's step, and applied there.
  const v1::Reply past = call(at(tilt_request(second, 20.0), 500));
  EXPECT_EQ(past.error().field(), "at_step");
  v1::Request pause;
  pause.mutable_pause()->set_run_id(second);
  EXPECT_EQ(call_ok(pause).effective_step(), 1000);
  // A scheduled stop waits for its step; it does not end the queued run now.
  EXPECT_EQ(call_ok(at(stop(second), 5000)).effective_step(), 5000);
  EXPECT_EQ(info(second).phase(), v1::RUN_PHASE_QUEUED);
  call_ok(stop(first));
  ASSERT_TRUE(eventually([&] { return info(second).phase() == v1::RUN_PHASE_PAUSED; }, 60000ms));
  EXPECT_EQ(info(second).step(), 1000);
}

}  // namespace

// A request sent again under its id (its reply lost to a slow network, or a
// client started again) is answered with the step it was logged at and not
// logged or applied twice: neither while the run is held, nor once the run
// has passed the step, nor after a kill -9 (the log is read back). The same
// id with other bytes (another client's numbering) is a new command.
TEST_F(Schedule, ARequestSentAgainUnderItsIdIsLoggedAndAppliedOnce) {
  start_server();
  const std::string run = start_held();
  ASSERT_TRUE(held_at(run, 0));
  const v1::Request tilt = at(tilt_request(run, 30.0), 300);
  const v1::Reply first = client_->request(tilt, 7001);
  ASSERT_TRUE(first.ok()) << first.error().reason();
  const v1::Reply again = client_->request(tilt, 7001);
  ASSERT_TRUE(again.ok()) << again.error().reason();
  EXPECT_EQ(again.effective_step(), first.effective_step());
  const v1::Reply other = client_->request(at(tilt_request(run, 31.0), 300), 7001);
  EXPECT_TRUE(other.ok()) << "the same id with other bytes is another command";
  call_ok(hold(run, 800));
  ASSERT_TRUE(held_at(run, 800));
  // Past its step: a copy is still answered as the first, not refused as past.
  const v1::Reply late = client_->request(tilt, 7001);
  EXPECT_TRUE(late.ok()) << late.error().field() << ": " << late.error().reason();
  EXPECT_EQ(late.effective_step(), 300);
  server_->kill(SIGKILL);
  start_server();
  ASSERT_TRUE(held_at(run, 800));  // its log's hold
  const v1::Reply restarted = client_->request(tilt, 7001);
  EXPECT_TRUE(restarted.ok()) << restarted.error().reason();
  EXPECT_EQ(restarted.effective_step(), 300);
  int tilts = 0;
  for (const v1::EventRecord& r : log_of(run)) tilts += r.command().has_set_tilt();
  EXPECT_EQ(tilts, 2) << "the tilt to 30 once and the other command once";
}

// After a restart a run replays from its last checkpoint, which may lie
// before steps its earlier life had reached. A command sent for "now" then
// (the release of a hold, say) must come after every command that life had
// taken: logged at the replay's step, it was applied first and undone by an
// older Hold replayed after it, and the run stayed held for good (the kill
// soak's rare hang). Here the restarted run waits in the queue (one slot,
// held by another run), so the release meets it before its replay.
TEST_F(Schedule, ACommandForNowAfterARestartComesAfterWhatTheRunHadTaken) {
  start_server({"--max-runs", "2"});
  const std::string blocker = start_held();  // accepted first: it takes the slot after the restart
  const std::string run = start_held(0.1);   // 1000 steps
  ASSERT_TRUE(held_at(run, 0));
  call_ok(at(checkpoint(run), 100));
  call_ok(hold(run, 100));  // sent for now: logged at 0
  ASSERT_TRUE(held_at(run, 100));
  const std::filesystem::path saved = run_path(run) / "checkpoint.h5";
  ASSERT_TRUE(eventually(
      [&] { return std::filesystem::exists(saved) && chute_io::read_checkpoint_step(saved.string()) == 100; },
      30000ms));
  call_ok(hold(run, 300));  // logged at 100
  ASSERT_TRUE(held_at(run, 300));
  call_ok(hold(run, 600));  // logged at 300
  ASSERT_TRUE(held_at(run, 600));
  server_->kill(SIGKILL);  // no checkpoint since 100
  start_server({"--max-runs", "1"});
  ASSERT_EQ(info(run).phase(), v1::RUN_PHASE_QUEUED);
  const v1::Reply release = call_ok(hold(run, std::nullopt));
  EXPECT_GE(release.effective_step(), 300) << "the run had reached 600; its hold for now was logged at 300";
  call_ok(stop(blocker));
  EXPECT_TRUE(finished(run, 60000ms)) << "held at " << info(run).step();
  const auto records = log_of(run);
  ASSERT_FALSE(records.empty());
  EXPECT_TRUE(records.back().command().has_hold());
  EXPECT_GE(records.back().step(), 300);
}

// A run may reach its end between a command's logging and its reply (the
// reply lost, the server killed): the copy the client sends then is
// answered as the first was, before and after a restart, while a new
// command to the ended run is still refused.
TEST_F(Schedule, ACopySentAfterItsRunEndedIsAnsweredAsTheFirst) {
  start_server();
  const std::string run = start_held(0.05);  // 500 steps
  ASSERT_TRUE(held_at(run, 0));
  const v1::Request release = hold(run, std::nullopt);
  const v1::Reply first = client_->request(release, 7101);
  ASSERT_TRUE(first.ok()) << first.error().reason();
  ASSERT_TRUE(finished(run));
  ASSERT_TRUE(eventually([&] { return info(run).phase() == v1::RUN_PHASE_FINISHED; }, 10000ms));
  const auto expect_answered_as_first = [&](const char* when) {
    const v1::Reply again = client_->request(release, 7101);
    EXPECT_TRUE(again.ok()) << when << ": " << again.error().reason();
    EXPECT_EQ(again.effective_step(), first.effective_step()) << when;
    const v1::Reply other = client_->request(release, 7102);
    EXPECT_FALSE(other.ok()) << when << ": a new command to an ended run";
    EXPECT_EQ(other.error().reason(), run + " has ended") << when;
  };
  expect_answered_as_first("the run ended in this server");
  server_->kill(SIGKILL);
  start_server();
  expect_answered_as_first("the run ended before this server started");
  int holds = 0;
  for (const v1::EventRecord& r : log_of(run)) holds += r.command().has_hold();
  EXPECT_EQ(holds, 1) << "the release logged once";
}
