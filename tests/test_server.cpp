// The server in-process: its pieces (stream bookkeeping, control state,
// config files) and the wire protocol over loopback.
#include <gtest/gtest.h>

#include <atomic>
#include <fstream>
#include <iostream>
#include <iterator>
#include <map>
#include <mutex>
#include <thread>

#include "chute/accuracy.hpp"
#include "chute_io/checkpoint.hpp"
#include "chuted/admission.hpp"
#include "chuted/log.hpp"
#include "chuted/options.hpp"
#include "chuted/request_head.hpp"
#include "chuted/run_control.hpp"
#include "chuted/run_dir.hpp"
#include "chuted/run_loop.hpp"
#include "chuted/run_publisher.hpp"
#include "chuted/run_replay.hpp"
#include "chuted/server.hpp"
#include "chuted/stream_cache.hpp"
#include "test_server_util.hpp"

using namespace server_test;
using chute::server::RunControl;
using chute::server::Server;
using chute::server::ServerOptions;
using chute::server::StreamCache;

// A run numbers its own messages, per kind from 1, and sends them
// serialised with their topic; the I/O thread's cache keeps the latest.
TEST(RunPublisher, NumbersPerKindFromOneAndTheCacheKeepsTheLatest) {
  zmq::context_t ctx;
  zmq::socket_t pull(ctx, zmq::socket_type::pull);
  pull.bind("inproc://publisher-test");
  chute::server::RunPublisher publisher(ctx, "inproc://publisher-test", "run-1", 42);
  StreamCache cache;
  const auto next = [&] {
    std::vector<zmq::message_t> frames;
    EXPECT_TRUE(zmq::recv_multipart(pull, std::back_inserter(frames)));
    EXPECT_EQ(frames.size(), 3u);
    EXPECT_EQ(frames[0].to_string(), "S");
    v1::StreamMessage m;
    EXPECT_TRUE(m.ParseFromArray(frames[2].data(), static_cast<int>(frames[2].size())));
    cache.remember(frames[1].to_string(), frames[2]);
    return std::pair{frames[1].to_string(), m};
  };
  v1::StreamMessage trace;
  trace.mutable_header()->set_run_id("run-1");
  trace.mutable_trace();
  publisher.stream(trace);
  auto [topic, first] = next();
  EXPECT_EQ(topic, "run-1/trace");
  EXPECT_EQ(first.header().sequence(), 1u);
  EXPECT_EQ(first.header().server_instance(), 42u);
  trace.mutable_header()->set_step(7);
  publisher.stream(trace);
  EXPECT_EQ(next().second.header().sequence(), 2u);
  v1::StreamMessage status;
  status.mutable_header()->set_run_id("run-1");
  status.mutable_status();
  publisher.stream(status);
  const auto [status_topic, numbered] = next();
  EXPECT_EQ(status_topic, "run-1/status");
  EXPECT_EQ(numbered.header().sequence(), 1u);  // its own kind's numbering

  zmq::message_t other("x", 1);
  cache.remember("run-10/trace", other);  // a prefix of run-1's topics only as "run-1/"
  const auto latest = cache.latest_matching(chute::server::stream_topic("run-1", ""));
  ASSERT_EQ(latest.size(), 2u);
  EXPECT_EQ(latest[0].first, "run-1/status");
  EXPECT_EQ(latest[1].first, "run-1/trace");
  v1::StreamMessage back;
  ASSERT_TRUE(back.ParseFromString(latest[1].second));
  EXPECT_EQ(back.header().step(), 7);
  EXPECT_EQ(cache.latest_matching("").size(), 3u);
}

// The run loop knows no transport: driven here through its shared queue
// and a RunOutput that only collects, with no ZeroMQ socket anywhere, it
// logs and acknowledges a scheduled tilt, applies it at its step, streams
// and ends at its run_time with the tilt in its final state.
namespace {
struct CollectedOutput : chute::server::RunOutput {
  std::vector<v1::StreamMessage> stream_messages;
  std::vector<std::pair<std::string, v1::Reply>> replies;
  void stream(v1::StreamMessage& m) override { stream_messages.push_back(m); }
  void reply(const std::string& identity, const v1::Reply& r) override { replies.emplace_back(identity, r); }
};

// A run "run-1" of `scene` in `dir`, for 500 steps of 1e-4 tau, its
// StartRun logged: what run_loop needs without a server.
chute::server::RunSetup loop_setup(const std::filesystem::path& dir, const v1::Scene& scene) {
  chute::server::RunSetup setup;
  setup.id = "run-1";
  setup.paths = chute::server::run_paths(dir.string(), "run-1");
  std::filesystem::create_directories(setup.paths.dir);
  setup.config = chute::scenefile::to_run_config(scene);
  setup.scene = chute::scenefile::to_proto(setup.config);
  setup.run_time = 0.05;
  setup.log = std::make_unique<chute::eventlog::EventLogWriter>(setup.paths.events);
  setup.log->append(chute::server::record_of(start_request(setup.scene, 0.05), 0));
  return setup;
}
}  // namespace

TEST(RunLoop, RunsWithoutATransport) {
  const auto dir = temp_dir("chuted-loop");
  chute::server::RunSetup setup = loop_setup(dir, tiny_scene());
  chute::server::RunShared shared;
  v1::Request tilt = tilt_request("run-1", 19.5);
  tilt.set_request_id(7);
  tilt.set_at_step(200);
  shared.queue.push_back({"client", tilt});
  CollectedOutput out;
  chute::server::run_loop(setup, shared, out);

  ASSERT_EQ(out.replies.size(), 1u);
  EXPECT_EQ(out.replies[0].first, "client");
  EXPECT_TRUE(out.replies[0].second.ok());
  EXPECT_EQ(out.replies[0].second.effective_step(), 200);
  EXPECT_EQ(shared.phase.load(), v1::RUN_PHASE_FINISHED);
  EXPECT_EQ(shared.step.load(), 500);
  EXPECT_EQ(shared.tilt.load(), 19.5);
  int traces = 0;
  bool applied = false, finished = false;
  for (const auto& m : out.stream_messages) {
    traces += m.has_trace();
    applied =
        applied || (m.has_applied_command() && m.applied_command().step() == 200 && m.header().step() == 200);
    finished = finished || (m.has_status() && m.status().event() == v1::RunStatus::FINISHED);
  }
  EXPECT_EQ(traces, 5);  // every 100 steps
  EXPECT_TRUE(applied);
  EXPECT_TRUE(finished);
  EXPECT_EQ(chute_io::read_checkpoint(setup.paths.final_state).state.tilt_deg, 19.5);
  const auto log = chute::eventlog::read_event_log(setup.paths.events);
  ASSERT_EQ(log.records.size(), 2u);
  EXPECT_EQ(log.records[1].command().request_id(), 7u);
  EXPECT_EQ(log.records[1].step(), 200);
  std::filesystem::remove_all(dir);
}

// The stream says what the run applied: each trace the tilt its step
// integrated with, a ramp's value step by step (worked out here from the
// ramp: from the step after its command, at its rate, to its target), and
// each profile frame the range of its window's tilts.
TEST(RunLoop, TracesCarryTheTiltTheirStepIntegratedWithAndFramesTheirRange) {
  const auto dir = temp_dir("chuted-loop-tilt");
  v1::Scene scene = tiny_scene();
  scene.set_trace_interval(10);
  chute::server::RunSetup setup = loop_setup(dir, scene);
  chute::server::RunShared shared;
  constexpr std::int64_t kRampAt = 120;
  constexpr double kRate = 40.0, kTarget = 22.5, kDt = 1e-4;  // 24 -> 22.5 in 375 steps
  v1::Request ramp = tilt_request("run-1", kTarget);
  ramp.mutable_set_tilt()->set_ramp_rate_deg_per_tau(kRate);
  ramp.set_at_step(kRampAt);
  shared.queue.push_back({"client", ramp});
  CollectedOutput out;
  chute::server::run_loop(setup, shared, out);
  const double start = setup.config.scene.tilt_deg;
  ASSERT_EQ(start, 24.0);
  const auto expected = [&](std::int64_t step) {  // the tilt that integrated step - 1 -> step
    if (step <= kRampAt) return start;
    return std::max(kTarget, start - kRate * (static_cast<double>(step - kRampAt) * kDt));
  };
  int traces = 0, frames = 0;
  for (const auto& m : out.stream_messages) {
    if (m.has_trace()) {
      ++traces;
      ASSERT_TRUE(m.trace().has_tilt_deg());
      EXPECT_NEAR(m.trace().tilt_deg(), expected(m.header().step()), 1e-12) << "step " << m.header().step();
    }
    if (m.has_profile()) {
      ++frames;
      const v1::ProfileFrame& f = m.profile();
      double low = 90.0, high = 0.0;
      for (std::int64_t s = f.start_step() + 1; s <= f.end_step(); ++s) {
        low = std::min(low, expected(s));
        high = std::max(high, expected(s));
      }
      EXPECT_NEAR(f.min_tilt_deg(), low, 1e-12) << "frame ending at step " << f.end_step();
      EXPECT_NEAR(f.max_tilt_deg(), high, 1e-12) << "frame ending at step " << f.end_step();
    }
  }
  EXPECT_EQ(traces, 50);
  EXPECT_EQ(frames, 1);
  EXPECT_NEAR(shared.tilt.load(), kTarget, 1e-12);
  std::filesystem::remove_all(dir);
}

// A restarted run takes its log by step, in log order within a step; what
// the restored state holds only sets the control state; commands logged
// while it waited to start are never in a saved state; a Hold waiting for a
// flow state that a later server-made Hold resolved is marked so.
TEST(RunReplay, OrdersByStepKeepsLogOrderAndSplitsAtTheRestoredStep) {
  const auto record = [](v1::Request r, std::uint64_t id, std::int64_t step) {
    r.set_request_id(id);
    return chute::server::record_of(r, step);
  };
  v1::Request wait_steady;
  wait_steady.mutable_hold()->set_until_flow_state(v1::FLOW_STATE_STEADY);
  v1::Request reached;
  reached.mutable_hold()->set_step(80);
  reached.mutable_hold()->set_reached_flow_state(v1::FLOW_STATE_STEADY);
  v1::Request pause, checkpoint;
  pause.mutable_pause()->set_run_id("run-1");
  checkpoint.mutable_checkpoint()->set_run_id("run-1");
  const std::vector<v1::EventRecord> logged{record(start_request(tiny_scene()), 1, 0),
                                            record(tilt_request("run-1", 20.0), 2, 100),
                                            record(pause, 3, 50),
                                            record(wait_steady, 4, 30),
                                            record(reached, 0, 80),
                                            record(checkpoint, 5, 100)};
  const std::vector<v1::EventRecord> while_queued{record(tilt_request("run-1", 21.0), 6, 40)};
  const auto ids = [](const std::vector<chute::server::ReplayedRecord>& rs) {
    std::vector<std::uint64_t> out;
    for (const auto& r : rs) out.push_back(r.record.command().request_id());
    return out;
  };

  const auto fresh = chute::server::plan_replay(logged, while_queued, std::nullopt);
  EXPECT_TRUE(fresh.in_state.empty());
  EXPECT_EQ(ids(fresh.to_apply), (std::vector<std::uint64_t>{4, 6, 3, 0, 2, 5}));

  const auto resumed = chute::server::plan_replay(logged, while_queued, 60);
  EXPECT_EQ(ids(resumed.in_state), (std::vector<std::uint64_t>{4, 3}));
  EXPECT_EQ(ids(resumed.to_apply), (std::vector<std::uint64_t>{6, 0, 2, 5}));
  EXPECT_TRUE(resumed.in_state[0].wait_resolved);   // the wait for STEADY: resolved at step 80
  EXPECT_FALSE(resumed.to_apply[1].wait_resolved);  // the server's own Hold
}

TEST(RunControl, RampIsAPureFunctionOfTheCommand) {
  RunControl c(24.0, 1e-3, 1.0);
  EXPECT_EQ(c.end_step(), 1000);
  v1::Request r = tilt_request("run-1", 20.0);
  r.mutable_set_tilt()->set_ramp_rate_deg_per_tau(2.0);
  c.apply(r, 100);
  EXPECT_DOUBLE_EQ(c.tilt_for_step(99), 24.0);
  EXPECT_DOUBLE_EQ(c.tilt_for_step(100), 24.0 - 2.0 * 1e-3);
  EXPECT_DOUBLE_EQ(c.tilt_for_step(1099), 22.0);
  EXPECT_DOUBLE_EQ(c.tilt_for_step(5000), 20.0);
  // A new ramp starts from where the old one is.
  RunControl d = c;
  v1::Request up = tilt_request("run-1", 30.0);
  up.mutable_set_tilt()->set_ramp_rate_deg_per_tau(1.0);
  d.apply(up, 1100);
  EXPECT_DOUBLE_EQ(d.tilt_for_step(1099), c.tilt_for_step(1099));
  EXPECT_GT(d.tilt_for_step(1200), d.tilt_for_step(1099));
  d.apply(tilt_request("run-1", 10.0), 2000);
  EXPECT_DOUBLE_EQ(d.tilt_for_step(2000), 10.0);
  v1::Request pause;
  pause.mutable_pause()->set_run_id("run-1");
  d.apply(pause, 2000);
  EXPECT_TRUE(d.paused());
}

TEST(Options, ConfigFileKeyValueAndJsonAndCommandLineWins) {
  const auto dir = temp_dir("chuted-options");
  {
    std::ofstream f(dir / "a.conf");
    f << "# comment\ncommands = tcp://127.0.0.1:6000\nrun-dir=/tmp/x\nthreads = 3\n";
  }
  ServerOptions o;
  chute::server::apply_config_file((dir / "a.conf").string(), o, {"threads"});
  EXPECT_EQ(o.commands, "tcp://127.0.0.1:6000");
  EXPECT_EQ(o.run_dir, "/tmp/x");
  EXPECT_EQ(o.threads, 1);
  {
    std::ofstream f(dir / "b.json");
    f << R"({"stream": "tcp://127.0.0.1:7000", "run_dir": "r", "threads": 2})";
  }
  chute::server::apply_config_file((dir / "b.json").string(), o, {});
  EXPECT_EQ(o.stream, "tcp://127.0.0.1:7000");
  EXPECT_EQ(o.run_dir, "r");
  EXPECT_EQ(o.threads, 2);
  {
    std::ofstream f(dir / "c.conf");
    f << "colour = red\n";
  }
  EXPECT_THROW(chute::server::apply_config_file((dir / "c.conf").string(), o, {}), std::runtime_error);
  {
    std::ofstream f(dir / "d.conf");
    f << "max-particles = 7000\nmax_total_particles = 9000\nmax-request-bytes = 4096\n";
  }
  chute::server::apply_config_file((dir / "d.conf").string(), o, {});
  EXPECT_EQ(o.max_particles, 7000);
  EXPECT_EQ(o.max_total_particles, 9000);
  EXPECT_EQ(o.max_request_bytes, 4096);
  {
    std::ofstream f(dir / "e.conf");
    f << "max-particles = 0\n";
  }
  EXPECT_THROW(chute::server::apply_config_file((dir / "e.conf").string(), o, {}), std::runtime_error);
  {
    std::ofstream f(dir / "g.conf");
    f << "max-run-memory = 4GB\nmax_total_memory = 512MiB\n";
  }
  chute::server::apply_config_file((dir / "g.conf").string(), o, {});
  EXPECT_EQ(o.max_run_memory, 4'000'000'000LL);
  EXPECT_EQ(o.max_total_memory, 512LL * 1024 * 1024);
  for (const char* bad : {"max-runs = 2x\n", "max-runs = -1\n", "max-runs = 99999999999\n",
                          "max-particles = 7e3\n", "max-run-memory = lots\n", "max-total-memory = -1GB\n"}) {
    std::ofstream(dir / "f.conf") << bad;
    EXPECT_THROW(chute::server::apply_config_file((dir / "f.conf").string(), o, {}), std::runtime_error)
        << bad;
  }
  std::filesystem::remove_all(dir);
}

TEST(RunDir, IdsContinueAfterTheHighest) {
  const auto dir = temp_dir("chuted-ids");
  EXPECT_EQ(chute::server::next_run_number(dir.string()), 1);
  std::filesystem::create_directories(dir / "run-2");
  std::filesystem::create_directories(dir / "run-10");
  std::filesystem::create_directories(dir / "run-x");
  EXPECT_EQ(chute::server::next_run_number(dir.string()), 11);
  EXPECT_EQ(chute::server::run_number("run-01"), 0);
  std::filesystem::remove_all(dir);
}

class ServerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = temp_dir("chuted-test");
    ServerOptions o;
    o.commands = "tcp://127.0.0.1:*";
    o.stream = "tcp://127.0.0.1:*";
    o.run_dir = dir_.string();
    server_ = std::make_unique<Server>(o);
    thread_ = std::thread([this] { server_->serve(stop_); });
  }
  void TearDown() override {
    stop_ = true;
    thread_.join();
    server_.reset();
    std::filesystem::remove_all(dir_);
  }
  std::filesystem::path dir_;
  std::unique_ptr<Server> server_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
  zmq::context_t ctx_;
};

TEST_F(ServerTest, StreamsProfilesAndTracesAndAppliesTiltAtTheRepliedStep) {
  Subscriber sub(ctx_, server_->stream_endpoint(), "");
  Client client(ctx_, server_->commands_endpoint());
  std::this_thread::sleep_for(200ms);  // let the subscription arrive
  const v1::Reply started = client.request(start_request(tiny_scene()), 1);
  ASSERT_TRUE(started.ok()) << started.error().reason();
  ASSERT_EQ(started.runs_size(), 1);
  const std::string id = started.runs(0).run_id();
  EXPECT_EQ(id, "run-1");
  EXPECT_TRUE(std::filesystem::exists(dir_ / id / "scene.json"));

  const auto trace = sub.wait_for([&](const Received& r) { return r.topic == id + "/trace"; });
  ASSERT_TRUE(trace);
  EXPECT_EQ(trace->message.header().run_id(), id);
  EXPECT_EQ(trace->message.header().sequence(), 1u);
  EXPECT_EQ(trace->message.trace().mobile_count(), 300u);
  const auto profile = sub.wait_for([&](const Received& r) { return r.topic == id + "/profile"; });
  ASSERT_TRUE(profile);
  EXPECT_GT(profile->message.profile().z_size(), 0);
  EXPECT_EQ(profile->message.profile().samples(), 10);

  const v1::Reply tilted = client.request(tilt_request(id, 20.0), 2);
  ASSERT_TRUE(tilted.ok()) << tilted.error().reason();
  ASSERT_TRUE(tilted.has_effective_step());
  const auto command = sub.wait_for([&](const Received& r) { return r.topic == id + "/command"; });
  ASSERT_TRUE(command);
  EXPECT_EQ(command->message.applied_command().step(), tilted.effective_step());
  EXPECT_EQ(command->message.header().step(), tilted.effective_step());
  EXPECT_EQ(command->message.applied_command().command().set_tilt().tilt_deg(), 20.0);

  // A late subscriber gets the latest of each kind in the reply to Status
  // {latest}; the stream itself sends nothing again (to it or to anyone).
  Subscriber late(ctx_, server_->stream_endpoint(), id + "/command");
  v1::Request latest;
  latest.mutable_status()->set_run_id(id);
  latest.mutable_status()->set_latest(true);
  const v1::Reply with_latest = client.request(latest, 30);
  ASSERT_TRUE(with_latest.ok());
  std::map<std::string, v1::StreamMessage> newest;
  for (const std::string& bytes : with_latest.latest_messages()) {
    v1::StreamMessage m;
    ASSERT_TRUE(m.ParseFromString(bytes));
    EXPECT_EQ(m.header().run_id(), id);
    newest[std::string(v1::StreamMessage::descriptor()->FindFieldByNumber(m.body_case())->name())] = m;
  }
  ASSERT_TRUE(newest.count("applied_command"));
  EXPECT_EQ(newest["applied_command"].header().sequence(), command->message.header().sequence());
  EXPECT_TRUE(newest.count("trace") && newest.count("profile") && newest.count("status"));
  EXPECT_FALSE(late.wait_for([&](const Received&) { return true; }, 500ms))
      << "a subscription made the stream re-send";

  v1::Request status;
  status.mutable_status();
  const v1::Reply st = client.request(status, 3);
  ASSERT_TRUE(st.ok());
  ASSERT_EQ(st.runs_size(), 1);
  EXPECT_EQ(st.runs(0).phase(), v1::RUN_PHASE_RUNNING);
  EXPECT_EQ(st.runs(0).scene().pile_count(), 300);

  v1::Request stop;
  stop.mutable_stop()->set_run_id(id);
  const v1::Reply stopped = client.request(stop, 4);
  ASSERT_TRUE(stopped.ok());
  const auto ended = sub.wait_for([&](const Received& r) {
    return r.topic == id + "/status" && r.message.status().event() == v1::RunStatus::STOPPED;
  });
  ASSERT_TRUE(ended);
  EXPECT_TRUE(std::filesystem::exists(dir_ / id / "finished"));
  EXPECT_TRUE(std::filesystem::exists(dir_ / id / "final.h5"));
  const v1::Reply late_tilt = client.request(tilt_request(id, 21.0), 5);
  EXPECT_FALSE(late_tilt.ok());
}

// The accuracy preset and the values it set travel with the run: in its
// status, its stored scene and its final checkpoint.
// One peer subscribes, unsubscribes and reconnects in a loop while another
// reads: the reader gets every message once, in sequence (before, every
// subscription made the server re-send its latest messages to everyone).
TEST_F(ServerTest, ASubscriptionFloodCostsAnotherReaderNothing) {
  Subscriber reader(ctx_, server_->stream_endpoint(), "");
  Client client(ctx_, server_->commands_endpoint());
  std::this_thread::sleep_for(200ms);  // let the subscription arrive
  const v1::Reply started = client.request(start_request(tiny_scene()), 1);
  ASSERT_TRUE(started.ok()) << started.error().reason();
  const std::string id = started.runs(0).run_id();
  ASSERT_TRUE(reader.wait_for([&](const Received& r) { return r.topic == id + "/trace"; }));

  std::atomic<bool> flooding{true};
  std::atomic<long> subscriptions{0};
  // The flooding peer reconnects on a new socket every 100 ms, not after a
  // fixed count: a socket's close finishes later on ZeroMQ's own threads, so
  // thousands of sockets a second would pile up past the context's socket and
  // file limits on a loaded machine and fail the test for the wrong reason.
  std::thread flood([&] {
    while (flooding.load()) {
      zmq::socket_t s(ctx_, zmq::socket_type::sub);
      s.set(zmq::sockopt::linger, 0);
      s.connect(server_->stream_endpoint());
      const auto opened = std::chrono::steady_clock::now();
      while (flooding.load() && std::chrono::steady_clock::now() - opened < 100ms) {
        s.set(zmq::sockopt::subscribe, id + "/");
        s.set(zmq::sockopt::unsubscribe, id + "/");
        s.set(zmq::sockopt::subscribe, "");
        subscriptions += 3;
      }
    }
  });
  // The flood goes on for at least 3 s and until the reader has had 25
  // traces during it: a slow build (a sanitizer's) sends fewer per second.
  const auto flood_began = std::chrono::steady_clock::now();
  std::size_t traces_during_flood = 0;
  (void)reader.wait_for(
      [&](const Received& r) {
        if (r.topic == id + "/trace") ++traces_during_flood;
        return traces_during_flood >= 25 && std::chrono::steady_clock::now() - flood_began >= 3000ms;
      },
      120000ms);
  flooding.store(false);
  flood.join();
  (void)reader.wait_for([](const Received&) { return false; }, 300ms);

  std::map<std::string, std::vector<std::uint64_t>> sequences;
  for (const Received& r : reader.seen)
    if (r.topic.rfind(id + "/", 0) == 0) sequences[r.topic].push_back(r.message.header().sequence());
  ASSERT_GT(sequences[id + "/trace"].size(), 20u);
  for (const auto& [topic, seq] : sequences)
    for (std::size_t i = 1; i < seq.size(); ++i)
      ASSERT_EQ(seq[i], seq[i - 1] + 1) << topic << ": message " << i << " of " << seq.size() << " after "
                                        << subscriptions.load() << " subscriptions by another peer";
  std::cout << "[ flood    ] " << subscriptions.load() << " subscriptions by one peer; the reader got "
            << sequences[id + "/trace"].size() << " traces and " << sequences[id + "/profile"].size()
            << " profiles, each once and none missing\n";
}

TEST_F(ServerTest, ARunSaysWhichAccuracyMadeIt) {
  Subscriber sub(ctx_, server_->stream_endpoint(), "");
  Client client(ctx_, server_->commands_endpoint());
  v1::Scene scene = tiny_scene();
  scene.set_accuracy("fast");
  const v1::Reply started = client.request(start_request(scene), 1);
  ASSERT_TRUE(started.ok()) << started.error().reason();
  const std::string id = started.runs(0).run_id();
  const chute::EngineParameters fast = chute::with_accuracy({}, chute::Accuracy::fast);
  v1::Request status;
  status.mutable_status();
  const v1::Reply st = client.request(status, 2);
  ASSERT_TRUE(st.ok());
  EXPECT_EQ(st.runs(0).scene().accuracy(), "fast");
  EXPECT_EQ(st.runs(0).scene().time_step(), fast.time_step);
  EXPECT_EQ(st.runs(0).scene().skin(), fast.skin);
  std::ifstream stored(dir_ / id / "scene.json");
  const std::string json((std::istreambuf_iterator<char>(stored)), std::istreambuf_iterator<char>());
  EXPECT_NE(json.find("\"accuracy\": \"fast\""), std::string::npos) << json;
  // Prepared first (a Stop while preparing leaves no final state).
  ASSERT_TRUE(sub.wait_for([&](const Received& r) {
    return r.topic == id + "/status" && r.message.status().event() == v1::RunStatus::STARTED;
  }));
  v1::Request stop;
  stop.mutable_stop()->set_run_id(id);
  ASSERT_TRUE(client.request(stop, 3).ok());
  ASSERT_TRUE(sub.wait_for([&](const Received& r) {
    return r.topic == id + "/status" && r.message.status().event() == v1::RunStatus::STOPPED;
  }));
  const chute_io::CheckpointContents final_state =
      chute_io::read_checkpoint((dir_ / id / "final.h5").string());
  EXPECT_NE(final_state.info.scene_description.find("\"accuracy\": \"fast\""), std::string::npos);
  EXPECT_EQ(final_state.state.parameters.time_step, fast.time_step);
  // An unknown preset is refused by name and starts nothing.
  scene.set_accuracy("sloppy");
  const v1::Reply refused = client.request(start_request(scene), 4);
  EXPECT_FALSE(refused.ok());
  EXPECT_EQ(refused.error().field(), "start_run.scene.accuracy") << refused.error().reason();
}

TEST_F(ServerTest, RefusesMalformedRequestsAndKeepsServing) {
  Client client(ctx_, server_->commands_endpoint());
  const auto expect_error = [&](const std::string& field_part) {
    const auto reply = client.receive();
    ASSERT_TRUE(reply);
    EXPECT_FALSE(reply->ok());
    EXPECT_NE(reply->error().field().find(field_part), std::string::npos) << reply->error().field();
    EXPECT_FALSE(reply->error().reason().empty());
  };
  client.send_frames({"", "a", "b"});
  expect_error("frames");
  client.send_frames({"only one frame"});
  expect_error("frames");
  client.send_frames({"", "\xff\xff\xff garbage"});
  expect_error("request");
  v1::Request empty;
  empty.set_request_id(9);
  client.send(empty);
  expect_error("command");
  client.send(tilt_request("run-77", 20.0));
  expect_error("set_tilt.run_id");
  client.send(tilt_request("", 20.0));
  expect_error("set_tilt.run_id");
  client.send(tilt_request("run-1", 120.0));
  expect_error("set_tilt.tilt_deg");
  v1::Scene bad = tiny_scene();
  bad.set_tilt_deg(120.0);
  client.send(start_request(bad));
  expect_error("start_run.scene.tilt_deg");
  bad = tiny_scene();
  bad.set_pile_count(-5);
  client.send(start_request(bad));
  expect_error("start_run.scene.pile_count");
  bad = tiny_scene();
  bad.set_time_step(1.0);
  client.send(start_request(bad));
  expect_error("start_run.scene.time_step");
  client.send(start_request(tiny_scene(), -1.0));
  expect_error("start_run.run_time");
  v1::Request pause;
  pause.mutable_pause();
  client.send(pause);
  expect_error("pause.run_id");
  // Nothing of that made a run.
  EXPECT_TRUE(chute::server::list_runs(dir_.string()).empty());
  v1::Request status;
  status.mutable_status();
  const v1::Reply st = client.request(status, 10);
  EXPECT_TRUE(st.ok());
  EXPECT_EQ(st.runs_size(), 0);
}

TEST(Log, PrintableEscapesControlBytesAndCutsLongText) {
  using chute::server::printable;
  EXPECT_EQ(printable("run-1\nforged\r\t\x01\\ \xc3\xa9", 100), "run-1\\nforged\\r\\t\\x01\\\\ \\xc3\\xa9");
  const std::string cut = printable(std::string(5000, 'x'), 300);
  EXPECT_LE(cut.size(), 300u + 40u);
  EXPECT_EQ(cut.substr(0, 300), std::string(300, 'x'));
  EXPECT_NE(cut.find("cut: 5000 bytes"), std::string::npos);
  // An escape is never split at the cut.
  EXPECT_EQ(printable("ab\n", 3).rfind("ab...", 0), 0u);
}

// What the log receives, line by line, while it lives.
class CapturedLog {
 public:
  CapturedLog() {
    chute::server::set_log_sink([this](const std::string& line) {
      std::lock_guard lock(mutex_);
      lines_.push_back(line);
    });
  }
  ~CapturedLog() { chute::server::set_log_sink({}); }
  std::vector<std::string> lines() {
    std::lock_guard lock(mutex_);
    return lines_;
  }

 private:
  std::mutex mutex_;
  std::vector<std::string> lines_;
};

TEST(Log, RefusalsAreRateLimitedAndTheDroppedAreCounted) {
  CapturedLog log;
  chute::server::RefusalLog refusals(3);
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < 10; ++i) refusals.refused("refused " + std::to_string(i), t0);
  EXPECT_EQ(log.lines().size(), 3u);
  refusals.refused("refused later", t0 + std::chrono::milliseconds(1500));
  const auto lines = log.lines();
  ASSERT_EQ(lines.size(), 4u);
  EXPECT_NE(lines[3].find("refused later (and 7 refusals before it not logged"), std::string::npos)
      << lines[3];
  EXPECT_EQ(refusals.dropped_total(), 7u);
}

// A hostile client: a 1 MB run id that carries a forged log line, then a
// flood of refused requests. The reply and the log are escaped and cut;
// the flood is logged at a bounded rate; every request still gets its reply.
TEST_F(ServerTest, AHostileRunIdCannotForgeALogLineAndAFloodIsRateLimited) {
  CapturedLog log;
  Client client(ctx_, server_->commands_endpoint());
  // A preset's name is echoed in its refusal: the forged line rides on it.
  v1::Scene scene = tiny_scene();
  scene.set_preset("chute-b\n2026-12-15T00:00:00 chuted info: forged line " + std::string(100000, 'x'));
  const v1::Reply reply = client.request(start_request(scene), 5);
  EXPECT_FALSE(reply.ok());
  EXPECT_EQ(reply.error().field(), "start_run.scene.preset");
  EXPECT_NE(reply.error().reason().find("\\n2026"), std::string::npos) << reply.error().reason();
  EXPECT_LE(reply.error().reason().size(), chute::server::kMaxEchoed + 40);
  EXPECT_EQ(reply.error().reason().find('\n'), std::string::npos);
  for (int i = 0; i < 200; ++i) client.send(tilt_request("run-" + std::to_string(1000 + i), 20.0));
  int replies = 0;
  while (replies < 200 && client.receive(5000ms)) ++replies;
  EXPECT_EQ(replies, 200);
  const auto lines = log.lines();
  int refusals = 0;
  for (const std::string& line : lines) {
    EXPECT_EQ(line.find('\n'), std::string::npos) << "a forged line";  // one line per call, never two
    EXPECT_LE(line.size(), chute::server::kMaxLogLine + 100);
    if (line.find("refused request") != std::string::npos) ++refusals;
  }
  // 201 refusals in a second or two, at most 10 a second logged.
  EXPECT_GE(refusals, 10);
  EXPECT_LE(refusals, 40);
}

// The request_id of a frame that cannot be parsed, read from its head:
// field 1 where the fields before it are well formed, skipped by length.
TEST(RequestHead, ReadsTheRequestIdFromAFramesHeadWithoutParsingIt) {
  v1::Request pause;
  pause.set_request_id(0x1234567890ull);
  pause.mutable_pause()->set_run_id(std::string(1 << 20, 'r'));
  const std::string whole = pause.SerializeAsString();
  EXPECT_EQ(chute::server::request_id_of(whole.data(), whole.size()), 0x1234567890ull);
  // Cut in the middle of the run id: the head still names the request.
  EXPECT_EQ(chute::server::request_id_of(whole.data(), 100), 0x1234567890ull);
  // Field 1 after a field that the head skips by its length.
  v1::Request late;
  late.mutable_status();
  std::string bytes = late.SerializeAsString();
  bytes += std::string("\x08\x2a", 2);  // field 1 = 42
  EXPECT_EQ(chute::server::request_id_of(bytes.data(), bytes.size()), 42u);
  // No field 1, a damaged head, a field 1 that is not a varint, nothing.
  EXPECT_EQ(chute::server::request_id_of(std::string(2 << 20, 'x').data(), 2 << 20), std::nullopt);
  EXPECT_EQ(chute::server::request_id_of("\x08", 1), std::nullopt);
  EXPECT_EQ(chute::server::request_id_of("\x0a\x05"
                                         "ab",
                                         4),
            std::nullopt);
  EXPECT_EQ(chute::server::request_id_of("", 0), std::nullopt);
  const std::string truncated_length("\x12\xff\xff\xff\x0f", 5);  // a 4 GB field in a 5-byte frame
  EXPECT_EQ(chute::server::request_id_of(truncated_length.data(), truncated_length.size()), std::nullopt);
}

// A frame too large to read, or one that does not parse, is refused naming
// the request_id of its head, so that the client can match the refusal.
TEST_F(ServerTest, AFrameThatCannotBeReadIsRefusedWithItsRequestId) {
  Client client(ctx_, server_->commands_endpoint());
  v1::Request pause;
  pause.set_request_id(77);
  pause.mutable_pause()->set_run_id(std::string(1 << 20, 'r'));
  client.send(pause);
  auto reply = client.receive();
  ASSERT_TRUE(reply);
  EXPECT_EQ(reply->request_id(), 77u);
  EXPECT_FALSE(reply->ok());
  EXPECT_EQ(reply->error().field(), "request");
  EXPECT_NE(reply->error().reason().find("more than max-request-bytes (1048576)"), std::string::npos);
  v1::Request status;
  status.set_request_id(78);
  status.mutable_status();
  client.send_frames({"", status.SerializeAsString() + "\xff"});  // a broken tag after a good head
  reply = client.receive();
  ASSERT_TRUE(reply);
  EXPECT_EQ(reply->request_id(), 78u);
  EXPECT_EQ(reply->error().reason(), "the payload does not parse as a chute.v1.Request");
}

// Admission: a request frame beyond max-request-bytes is refused unread, a
// run id outside its character set or length is refused, and a run beyond
// max-particles, or beyond max-total-particles with the runs not ended.
TEST_F(ServerTest, LimitsRefuseOversizedRequestsRunIdsAndParticleCounts) {
  Client client(ctx_, server_->commands_endpoint());
  client.send_frames({"", std::string(2 << 20, 'x')});
  auto reply = client.receive();
  ASSERT_TRUE(reply);
  EXPECT_EQ(reply->error().field(), "request");
  EXPECT_NE(reply->error().reason().find("more than max-request-bytes (1048576)"), std::string::npos);
  for (const std::string& id : {std::string("run-1\n"), std::string(65, 'a'), std::string("run 1")}) {
    const v1::Reply r = client.request(tilt_request(id, 20.0), 7);
    EXPECT_EQ(r.error().field(), "set_tilt.run_id") << id;
    EXPECT_NE(r.error().reason().find("not a run id"), std::string::npos) << r.error().reason();
  }
  // Free text: a label of at most 200 bytes, a file path of at most 4096, neither with control characters.
  const auto labelled = [&](const std::string& label) {
    v1::Request r = start_request(tiny_scene());
    r.mutable_start_run()->set_label(label);
    return r;
  };
  EXPECT_EQ(client.request(labelled(std::string(201, 'a')), 9).error().field(), "start_run.label");
  EXPECT_EQ(client.request(labelled("point\nforged"), 10).error().reason(), "no control characters");
  v1::Request from_file;
  from_file.mutable_start_run()->set_checkpoint_file(std::string(4097, 'f'));
  EXPECT_NE(client.request(from_file, 11).error().reason().find("at most 4096 bytes, got 4097"),
            std::string::npos);
  v1::Scene huge = tiny_scene();
  huge.set_pile_count(6'000'000);
  const v1::Reply r = client.request(start_request(huge), 8);
  EXPECT_EQ(r.error().field(), "start_run.scene.pile_count");
  EXPECT_NE(r.error().reason().find("more than max-particles (5000000)"), std::string::npos)
      << r.error().reason();
  EXPECT_TRUE(chute::server::list_runs(dir_.string()).empty());  // nothing was made of them

  // A server that allows 500 particles in all: one run of 300 fits, a second does not while the first lives.
  const auto dir = temp_dir("chuted-limits");
  ServerOptions o;
  o.commands = "tcp://127.0.0.1:*";
  o.stream = "tcp://127.0.0.1:*";
  o.run_dir = dir.string();
  o.max_total_particles = 500;
  Server small(o);
  std::atomic<bool> stop{false};
  std::thread serving([&] { small.serve(stop); });
  Client c2(ctx_, small.commands_endpoint());
  EXPECT_TRUE(c2.request(start_request(tiny_scene()), 1).ok());
  const v1::Reply second = c2.request(start_request(tiny_scene()), 2);
  EXPECT_EQ(second.error().field(), "start_run.scene.pile_count");
  EXPECT_NE(
      second.error().reason().find("with the 300 of the runs not ended more than max-total-particles (500)"),
      std::string::npos)
      << second.error().reason();
  stop = true;
  serving.join();
  std::filesystem::remove_all(dir);
}

// Before a run is built its needs are estimated (admission.hpp) and held
// against max-run-memory and max-total-memory: a pile too large and bins
// too fine are refused naming their field, a run that fits reports its
// estimate, and a second one is refused while the first lives.
TEST(ServerAdmission, ARunIsAdmittedByWhatItIsEstimatedToNeed) {
  const auto dir = temp_dir("chuted-memory");
  const std::int64_t tiny =
      chute::server::estimate_needs(chute::scenefile::to_run_config(tiny_scene())).memory_bytes();
  ServerOptions o;
  o.commands = "tcp://127.0.0.1:*";
  o.stream = "tcp://127.0.0.1:*";
  o.run_dir = dir.string();
  o.max_run_memory = 30'000'000;
  o.max_total_memory = tiny * 3 / 2;
  Server server(o);
  std::atomic<bool> stop{false};
  std::thread serving([&] { server.serve(stop); });
  zmq::context_t ctx;
  Client client(ctx, server.commands_endpoint());

  v1::Scene big = tiny_scene();
  big.set_pile_count(200000);
  big.set_length_x(100.0);
  big.set_length_y(100.0);
  const v1::Reply too_big = client.request(start_request(big), 1);
  EXPECT_FALSE(too_big.ok());
  EXPECT_EQ(too_big.error().field(), "start_run.scene.pile_count");
  EXPECT_NE(too_big.error().reason().find("more than max-run-memory (30 MB)"), std::string::npos)
      << too_big.error().reason();
  EXPECT_NE(too_big.error().reason().find("particles and pairs"), std::string::npos)
      << too_big.error().reason();

  v1::Scene fine = tiny_scene();
  fine.mutable_profile()->set_bin_width(0.001);
  fine.mutable_profile()->set_height(90.0);  // 91000 bins, under the 100000 a frame may have
  const v1::Reply too_fine = client.request(start_request(fine), 2);
  EXPECT_FALSE(too_fine.ok());
  EXPECT_EQ(too_fine.error().field(), "start_run.scene.profile.bin_width") << too_fine.error().reason();
  EXPECT_TRUE(chute::server::list_runs(dir.string()).empty());  // nothing was made of either

  const v1::Reply first = client.request(start_request(tiny_scene()), 3);
  ASSERT_TRUE(first.ok()) << first.error().reason();
  EXPECT_EQ(first.runs(0).memory_estimate_bytes(), tiny);
  EXPECT_GT(first.runs(0).checkpoint_estimate_bytes(), 0);
  const v1::Reply second = client.request(start_request(tiny_scene()), 4);
  EXPECT_FALSE(second.ok());
  EXPECT_NE(second.error().reason().find("with the " + chute::server::format_bytes(tiny) +
                                         " of the runs not ended more than max-total-memory"),
            std::string::npos)
      << second.error().reason();
  stop = true;
  serving.join();
  std::filesystem::remove_all(dir);
}

// A run on K MPI processes counts each rank's share (its domain widened by
// the halo where it is cut, checked against real ranks in Mpi.SameBitsOn*)
// beside chuted's own copy of the state: more than the run in chuted's
// process, each rank less than the whole, and the breakdown says so.
TEST(ServerAdmission, ARunOnRanksCountsEachRanksShare) {
  chute::scenefile::RunConfig config = chute::scenefile::to_run_config(tiny_scene());
  config.scene.length_x = 40.0;
  config.scene.pile_count = 8000;
  const chute::server::RunNeeds alone = chute::server::estimate_needs(config);
  config.processes = 4;
  const chute::server::RunNeeds ranks = chute::server::estimate_needs(config);
  EXPECT_EQ(alone.rank_simulation_bytes, 0);
  EXPECT_GT(ranks.rank_simulation_bytes, alone.simulation_bytes / 4);  // its ghosts beside its quarter
  EXPECT_LT(ranks.rank_simulation_bytes, alone.simulation_bytes / 2);
  EXPECT_EQ(ranks.memory_bytes(), alone.memory_bytes() + 4 * ranks.rank_simulation_bytes);
  EXPECT_NE(ranks.breakdown().find("4 MPI ranks of " +
                                   chute::server::format_bytes(ranks.rank_simulation_bytes) + " each"),
            std::string::npos)
      << ranks.breakdown();
}

TEST(ServerAdmission, SizesAreWrittenInPowersOfAThousand) {
  EXPECT_EQ(chute::server::format_bytes(999), "999 B");
  EXPECT_EQ(chute::server::format_bytes(30'000'000), "30 MB");
  EXPECT_EQ(chute::server::format_bytes(1'234'567'890), "1.23 GB");
}

namespace {
// A bare state (no scene in the file): a square monolayer and 40 layers of a
// lattice above it, 392 000 mobile particles; about a second to read and check.
void write_large_bare_state(const std::string& file) {
  chute::Particles p;
  const double length = 100.0;
  std::int32_t id = 0;
  for (int i = 0; i < 100; ++i)
    for (int j = 0; j < 100; ++j) p.add({i + 0.5, j + 0.5, 0.0}, {}, {}, 1.0, 1.0, true, id++);
  for (int k = 0; k < 40; ++k)
    for (int i = 0; i < 99; ++i)
      for (int j = 0; j < 99; ++j)
        p.add({i * 1.01 + 0.5, j * 1.01 + 0.5, 1.2 + k * 1.05}, {}, {}, 1.0, 1.0, false, id++);
  chute::PeriodicBox box;
  box.length_x = box.length_y = length;
  chute_io::write_checkpoint(
      file, chute::Simulation(std::move(p), box, chute::EngineParameters{}, 0.0).state(), {});
}
}  // namespace

// A run from a large saved state is read, checked (a restore of it) and
// written into its folder off the I/O thread (RunMaker): a Status sent
// after it is answered first, while the state is still being made into a
// run (before, the I/O thread did all of it and answered in order).
TEST_F(ServerTest, AStartRunFromALargeSavedStateDoesNotHoldStatus) {
  const std::string file = (dir_ / "large.h5").string();
  write_large_bare_state(file);
  Client client(ctx_, server_->commands_endpoint());
  v1::Request start;
  start.mutable_start_run()->set_checkpoint_file(file);
  start.mutable_start_run()->mutable_scene()->set_tilt_deg(0.0);
  start.set_request_id(1);
  v1::Request status;
  status.mutable_status();
  status.set_request_id(2);
  const auto t0 = std::chrono::steady_clock::now();
  client.send(start);
  client.send(status);
  const auto first = client.receive(60000ms);
  const auto t_first = std::chrono::steady_clock::now();
  const auto second = client.receive(120000ms);
  const auto t_second = std::chrono::steady_clock::now();
  ASSERT_TRUE(first && second);
  EXPECT_EQ(first->request_id(), 2u) << "Status waited for the StartRun from a saved state";
  EXPECT_EQ(second->request_id(), 1u);
  EXPECT_TRUE(second->ok()) << second->error().reason();
  using ms = std::chrono::duration<double, std::milli>;
  std::printf("Status answered after %.1f ms; the StartRun from 402000 particles after %.0f ms\n",
              ms(t_first - t0).count(), ms(t_second - t0).count());
  ASSERT_EQ(second->runs_size(), 1);
  v1::Request stop;
  stop.mutable_stop()->set_run_id(second->runs(0).run_id());
  EXPECT_TRUE(client.request(stop, 3).ok());
}

// A Shutdown while a run is being made from a saved state: that StartRun
// is answered as not started, and nothing of it stays for a restart.
TEST(ServerShutdown, AStartRunBeingMadeIsAnsweredAndLeavesNothing) {
  const auto dir = temp_dir("chuted-making");
  const std::string file = (dir / "large.h5").string();
  write_large_bare_state(file);
  const auto runs = dir / "runs";
  ServerOptions o;
  o.commands = "tcp://127.0.0.1:*";
  o.stream = "tcp://127.0.0.1:*";
  o.run_dir = runs.string();
  Server server(o);
  std::atomic<bool> stop{false};
  std::thread serving([&] { server.serve(stop); });
  zmq::context_t ctx;
  Client client(ctx, server.commands_endpoint());
  v1::Request start;
  start.mutable_start_run()->set_checkpoint_file(file);
  start.set_request_id(1);
  client.send(start);
  v1::Request shutdown;
  shutdown.mutable_shutdown();
  shutdown.set_request_id(2);
  client.send(shutdown);
  std::map<std::uint64_t, v1::Reply> replies;
  for (int k = 0; k < 2; ++k)
    if (auto r = client.receive(60000ms)) replies[r->request_id()] = *r;
  serving.join();
  ASSERT_EQ(replies.size(), 2u);
  EXPECT_TRUE(replies[2].ok());
  EXPECT_FALSE(replies[1].ok());
  EXPECT_NE(replies[1].error().reason().find("shutting down"), std::string::npos)
      << replies[1].error().reason();
  EXPECT_TRUE(chute::server::list_runs(runs.string()).empty());
  for (const auto& entry : std::filesystem::directory_iterator(runs))
    ADD_FAILURE() << "left in the run directory: " << entry.path();
  std::filesystem::remove_all(dir);
}

// A run whose preparation takes long (a big pile, a long settling) answers
// while it is prepared: a pause is logged and acknowledged at once, a Stop
// ends the preparation, is logged, and leaves the run stopped.
TEST_F(ServerTest, ARunBeingPreparedCanBePausedAndStopped) {
  Client client(ctx_, server_->commands_endpoint());
  v1::Scene slow = tiny_scene();
  slow.set_pile_count(40000);
  slow.set_length_x(20.0);
  slow.set_length_y(20.0);
  slow.mutable_preparation()->set_settle_time(200.0);
  slow.mutable_preparation()->set_settled_kinetic_energy(1e-30);  // never settled: it would take minutes
  const v1::Reply started = client.request(start_request(slow), 1);
  ASSERT_TRUE(started.ok());
  const std::string id = started.runs(0).run_id();
  v1::Request pause;
  pause.mutable_pause()->set_run_id(id);
  const auto t0 = std::chrono::steady_clock::now();
  const v1::Reply paused = client.request(pause, 2);
  EXPECT_TRUE(paused.ok()) << paused.error().reason();
  EXPECT_EQ(paused.effective_step(), 0);
  v1::Request status;
  status.mutable_status()->set_run_id(id);
  EXPECT_EQ(client.request(status, 3).runs(0).phase(), v1::RUN_PHASE_PREPARING);
  v1::Request stop;
  stop.mutable_stop()->set_run_id(id);
  const v1::Reply stopped = client.request(stop, 4);
  EXPECT_TRUE(stopped.ok()) << stopped.error().reason();
  // Far less than the preparation would take (minutes; under ASan, 17.8 s of
  // these commands beside other work ran past a bound of 15 s).
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 15s * kSanitizerSlowdown);
  EXPECT_TRUE(eventually([&] { return client.request(status, 5).runs(0).phase() == v1::RUN_PHASE_STOPPED; },
                         10000ms));
  // Both commands are in the run's log, so a restart lists it as stopped instead of preparing it again.
  std::ifstream log(dir_ / id / "events.log", std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(log)), std::istreambuf_iterator<char>());
  EXPECT_NE(bytes.find(id), std::string::npos);
  EXPECT_TRUE(std::filesystem::exists(dir_ / id / "finished"));
}

// A client that sends a request and vanishes before the reply: the reply has
// nowhere to go and is dropped (ZeroMQ delivers whole messages, so a request
// is never half received); the server keeps serving, and what was accepted
// stands.
TEST_F(ServerTest, AClientThatVanishesMidRequestLeavesTheServerServing) {
  {
    Client vanishing(ctx_, server_->commands_endpoint());
    v1::Request start = start_request(tiny_scene());
    start.set_request_id(1);
    vanishing.send(start);
    // Gone once the server has taken the request (the run's folder exists),
    // before its reply is read.
    ASSERT_TRUE(eventually([&] { return !chute::server::list_runs(dir_.string()).empty(); }, 20000ms));
  }  // closed with linger 0, the reply unread
  Client client(ctx_, server_->commands_endpoint());
  v1::Request status;
  status.mutable_status();
  const v1::Reply st = client.request(status, 3);
  ASSERT_TRUE(st.ok());
  ASSERT_EQ(st.runs_size(), 1) << "the run started by the vanished client stands";
  EXPECT_EQ(st.runs(0).run_id(), "run-1");
  v1::Request stop;
  stop.mutable_stop()->set_run_id("run-1");
  EXPECT_TRUE(client.request(stop, 4).ok());
}

TEST_F(ServerTest, PauseStopsSteppingButAnswersCommands) {
  Subscriber sub(ctx_, server_->stream_endpoint(), "run-1/");
  Client client(ctx_, server_->commands_endpoint());
  std::this_thread::sleep_for(200ms);
  ASSERT_TRUE(client.request(start_request(tiny_scene()), 1).ok());
  ASSERT_TRUE(sub.wait_for([](const Received& r) { return r.topic == "run-1/trace"; }));
  v1::Request pause;
  pause.mutable_pause()->set_run_id("run-1");
  const v1::Reply paused = client.request(pause, 2);
  ASSERT_TRUE(paused.ok());
  std::this_thread::sleep_for(300ms);
  const v1::Reply tilt = client.request(tilt_request("run-1", 22.0), 3);
  ASSERT_TRUE(tilt.ok());
  EXPECT_EQ(tilt.effective_step(), paused.effective_step());
  v1::Request checkpoint;
  checkpoint.mutable_checkpoint()->set_run_id("run-1");
  const v1::Reply ck = client.request(checkpoint, 4);
  ASSERT_TRUE(ck.ok());
  EXPECT_EQ(ck.effective_step(), paused.effective_step());
  EXPECT_TRUE(std::filesystem::exists(dir_ / "run-1" / "checkpoint.h5"));
  v1::Request resume;
  resume.mutable_resume()->set_run_id("run-1");
  ASSERT_TRUE(client.request(resume, 5).ok());
  const auto next = sub.wait_for([&](const Received& r) {
    return r.topic == "run-1/trace" && r.message.header().step() > paused.effective_step();
  });
  EXPECT_TRUE(next);
}
