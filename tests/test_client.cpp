// chutectl against a fake server (a ROUTER + XPUB pair in a thread speaking
// the wire protocol), the protocol-file parser, and the HDF5 recorder.
#include <google/protobuf/util/json_util.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <mutex>
#include <sstream>
#include <thread>
#include <vector>
#include <zmq.hpp>

#include "chute/scene.hpp"
#include "chute/v1/campaign.pb.h"
#include "chute/v1/commands.pb.h"
#include "chute/v1/stream.pb.h"
#include "chute_client/cli.hpp"
#include "chute_client/errors.hpp"
#include "chute_client/protocol.hpp"
#include "chute_client/recorder.hpp"
#include "chute_client/series.hpp"
#include "chute_client/stream.hpp"
#include "chute_client/watch.hpp"
#include "chute_files/hdf5_data.hpp"
#include "chute_io/checkpoint.hpp"
#include "chute_io/snapshot.hpp"
#include "chute_proto/command_values.hpp"
#include "small_pile.hpp"

namespace {

using namespace chute;
using namespace chute::client;
using Clock = std::chrono::steady_clock;

// The wire protocol's server side, in a thread: replies with `handler`,
// and publishes `on_subscribe(topic)`'s messages once a subscriber joins.
class FakeServer {
 public:
  using Handler = std::function<v1::Reply(const v1::Request&)>;
  using Publication = std::vector<std::pair<std::string, v1::StreamMessage>>;

  explicit FakeServer(Handler handler, std::function<Publication()> on_subscribe = {})
      : handler_(std::move(handler)),
        on_subscribe_(std::move(on_subscribe)),
        router_(context_, zmq::socket_type::router),
        xpub_(context_, zmq::socket_type::xpub) {
    router_.set(zmq::sockopt::linger, 0);
    xpub_.set(zmq::sockopt::linger, 0);
    router_.bind("tcp://127.0.0.1:*");
    xpub_.bind("tcp://127.0.0.1:*");
    commands = router_.get(zmq::sockopt::last_endpoint);
    stream = xpub_.get(zmq::sockopt::last_endpoint);
    thread_ = std::thread([this] { loop(); });
  }
  ~FakeServer() {
    stop_.store(true);
    thread_.join();
  }

  std::vector<v1::Request> requests() {
    std::lock_guard lock(mutex_);
    return requests_;
  }

  std::string commands, stream;

 private:
  void loop() {
    while (!stop_.load()) {
      zmq::pollitem_t items[] = {{router_.handle(), 0, ZMQ_POLLIN, 0}, {xpub_.handle(), 0, ZMQ_POLLIN, 0}};
      zmq::poll(items, 2, std::chrono::milliseconds(20));
      if (items[0].revents & ZMQ_POLLIN) {
        std::vector<zmq::message_t> frames;
        do {
          zmq::message_t frame;
          (void)router_.recv(frame);
          frames.push_back(std::move(frame));
        } while (router_.get(zmq::sockopt::rcvmore));
        // [identity, empty, Request]
        v1::Request request;
        EXPECT_EQ(frames.size(), 3u);
        EXPECT_EQ(frames.size() > 1 ? frames[1].size() : 1u, 0u);
        request.ParseFromArray(frames.back().data(), static_cast<int>(frames.back().size()));
        {
          std::lock_guard lock(mutex_);
          requests_.push_back(request);
        }
        v1::Reply reply = handler_(request);
        reply.set_request_id(request.request_id());
        std::string body;
        reply.SerializeToString(&body);
        router_.send(std::move(frames[0]), zmq::send_flags::sndmore);
        router_.send(zmq::message_t(), zmq::send_flags::sndmore);
        router_.send(zmq::buffer(body), zmq::send_flags::none);
      }
      if (items[1].revents & ZMQ_POLLIN) {
        zmq::message_t sub;
        (void)xpub_.recv(sub);
        if (sub.size() > 0 && static_cast<const char*>(sub.data())[0] == 1 && on_subscribe_) {
          std::this_thread::sleep_for(std::chrono::milliseconds(50));
          for (const auto& [topic, message] : on_subscribe_()) {
            std::string body;
            message.SerializeToString(&body);
            xpub_.send(zmq::buffer(topic), zmq::send_flags::sndmore);
            xpub_.send(zmq::buffer(body), zmq::send_flags::none);
          }
        }
      }
    }
  }

  Handler handler_;
  std::function<Publication()> on_subscribe_;
  zmq::context_t context_{1};
  zmq::socket_t router_, xpub_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  std::mutex mutex_;
  std::vector<v1::Request> requests_;
};

v1::Reply ok_reply() {
  v1::Reply reply;
  reply.set_ok(true);
  return reply;
}

v1::Reply standard_handler(const v1::Request& request) {
  v1::Reply reply = ok_reply();
  if (request.has_start_run()) reply.add_runs()->set_run_id("run-7");
  if (request.has_set_tilt() || request.has_pause() || request.has_resume() || request.has_stop())
    reply.set_effective_step(1234);
  if (request.has_status()) {
    v1::RunInfo* info = reply.add_runs();
    info->set_run_id(request.status().run_id().empty() ? "run-7" : request.status().run_id());
    info->set_phase(v1::RUN_PHASE_RUNNING);
    info->set_step(5000);
    info->set_time(0.5);
    info->set_tilt_deg(24);
    info->set_flow_state(v1::FLOW_STATE_STEADY);
    info->mutable_scene()->set_pile_count(6000);
    info->mutable_scene()->set_tilt_deg(24);
  }
  return reply;
}

struct Result {
  int code;
  std::string out, err;
};

Result cli(std::vector<std::string> args) {
  std::ostringstream out, err;
  const int code = run_cli(args, out, err);
  return {code, out.str(), err.str()};
}

std::vector<std::string> with(const FakeServer& server, std::vector<std::string> args) {
  std::vector<std::string> all = {"--commands", server.commands, "--stream", server.stream, "--timeout", "3"};
  all.insert(all.end(), args.begin(), args.end());
  return all;
}

std::filesystem::path temp_path(const std::string& name) {
  return std::filesystem::temp_directory_path() / ("test_client_" + std::to_string(getpid()) + "_" + name);
}

// Rows (and columns) of a dataset.
std::vector<hsize_t> shape(hid_t file, const std::string& path) {
  const chute_files::h5::Dataset dataset(H5Dopen2(file, path.c_str(), H5P_DEFAULT), "open " + path);
  const chute_files::h5::Dataspace space(H5Dget_space(dataset), "space " + path);
  hsize_t dims[2] = {0, 0};
  const int rank = H5Sget_simple_extent_dims(space, dims, nullptr);
  return std::vector<hsize_t>(dims, dims + rank);
}

template <class T>
std::vector<T> read_all(hid_t file, const std::string& path, hid_t type) {
  const chute_files::h5::Dataset dataset(H5Dopen2(file, path.c_str(), H5P_DEFAULT), "open " + path);
  const chute_files::h5::Dataspace space(H5Dget_space(dataset), "space " + path);
  std::vector<T> values(static_cast<std::size_t>(H5Sget_simple_extent_npoints(space)));
  if (!values.empty()) {
    EXPECT_GE(H5Dread(dataset, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()), 0);
  }
  return values;
}

// A stream message of each kind.
v1::StreamMessage message(const std::string& kind, std::uint64_t sequence, int bins = 4) {
  v1::StreamMessage m;
  m.mutable_header()->set_run_id("run-7");
  m.mutable_header()->set_sequence(sequence);
  m.mutable_header()->set_step(static_cast<std::int64_t>(sequence) * 100);
  m.mutable_header()->set_time(static_cast<double>(sequence) * 0.01);
  if (kind == "profile") {
    v1::ProfileFrame* f = m.mutable_profile();
    f->set_start_step(static_cast<std::int64_t>(sequence - 1) * 100);
    f->set_end_step(static_cast<std::int64_t>(sequence) * 100);
    f->set_samples(10);
    for (int b = 0; b < bins; ++b) {
      f->add_z(0.25 + 0.5 * b);
      f->add_velocity_x(b * 1.5);
      f->add_volume_fraction(0.58);
      f->mutable_stress_kinetic()->add_xz(0.01 * b);
      f->mutable_stress_contact()->add_zz(-1.0 * b);
    }
  } else if (kind == "trace") {
    m.mutable_trace()->set_kinetic_energy_per_particle(0.1 * static_cast<double>(sequence));
    m.mutable_trace()->set_mobile_count(6000);
    if (sequence != 6) m.mutable_trace()->set_tilt_deg(24.0 - 0.5 * static_cast<double>(sequence));
  } else if (kind == "command") {
    m.mutable_applied_command()->set_step(150);
    m.mutable_applied_command()->mutable_command()->set_request_id(99);
    m.mutable_applied_command()->mutable_command()->mutable_set_tilt()->set_tilt_deg(18);
  }
  return m;
}

v1::StreamMessage status_message(std::uint64_t sequence, v1::RunStatus::Event event) {
  v1::StreamMessage m = message("status", sequence);
  m.mutable_status()->set_event(event);
  m.mutable_status()->set_flow_state(v1::FLOW_STATE_STEADY);
  return m;
}

// ---- requests ----

TEST(ClientCommands, StartSendsThePresetAndOverridesAndPrintsTheRunId) {
  FakeServer server(standard_handler);
  const Result r =
      cli(with(server, {"start", "--preset", "standard", "--n", "2000", "--theta", "22", "--time", "50"}));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out, "run-7\n");
  const auto requests = server.requests();
  ASSERT_EQ(requests.size(), 1u);
  ASSERT_TRUE(requests[0].has_start_run());
  EXPECT_NE(requests[0].request_id(), 0u);
  const v1::StartRun& start = requests[0].start_run();
  EXPECT_EQ(start.scene().preset(), "standard");
  EXPECT_EQ(start.scene().pile_count(), 2000);
  EXPECT_DOUBLE_EQ(start.scene().tilt_deg(), 22);
  ASSERT_TRUE(start.has_run_time());
  EXPECT_DOUBLE_EQ(start.run_time(), 50);
}

TEST(ClientCommands, StartReadsASceneFile) {
  FakeServer server(standard_handler);
  const auto path = temp_path("scene.json");
  std::ofstream(path) << R"({"preset": "cessation", "pile_count": 3000, "contact": {"mu": 0.4}})";
  const Result r = cli(with(server, {"start", "--scene", path.string(), "--theta", "20"}));
  ASSERT_EQ(r.code, 0) << r.err;
  const v1::Scene scene = server.requests().at(0).start_run().scene();
  EXPECT_EQ(scene.preset(), "cessation");
  EXPECT_EQ(scene.pile_count(), 3000);
  EXPECT_DOUBLE_EQ(scene.contact().mu(), 0.4);
  EXPECT_DOUBLE_EQ(scene.tilt_deg(), 20);
  EXPECT_FALSE(server.requests().at(0).start_run().has_run_time());
  std::ofstream(path) << R"({"tilt_dge": 3})";
  const Result bad = cli(with(server, {"start", "--scene", path.string()}));
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("tilt_dge"), std::string::npos) << bad.err;
  std::filesystem::remove(path);
}

TEST(ClientCommands, TiltSendsTheAngleAndRateAndPrintsTheEffectiveStep) {
  FakeServer server(standard_handler);
  Result r = cli(with(server, {"tilt", "run-7", "18", "--rate", "2"}));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out, "1234\n");
  r = cli(with(server, {"tilt", "run-7", "0"}));
  ASSERT_EQ(r.code, 0) << r.err;
  const auto requests = server.requests();
  ASSERT_EQ(requests.size(), 2u);
  const v1::SetTilt ramp = requests[0].set_tilt();
  EXPECT_EQ(ramp.run_id(), "run-7");
  EXPECT_DOUBLE_EQ(ramp.tilt_deg(), 18);
  EXPECT_DOUBLE_EQ(ramp.ramp_rate_deg_per_tau(), 2);
  EXPECT_TRUE(requests[1].set_tilt().has_tilt_deg());  // 0 is sent, not left out
  EXPECT_DOUBLE_EQ(requests[1].set_tilt().tilt_deg(), 0);
  EXPECT_FALSE(requests[1].set_tilt().has_ramp_rate_deg_per_tau());
  EXPECT_NE(requests[0].request_id(), requests[1].request_id());
}

TEST(ClientCommands, RunCommandsNameTheRun) {
  FakeServer server(standard_handler);
  for (const std::string verb : {"pause", "resume", "stop", "checkpoint", "status"}) {
    const Result r = cli(with(server, {verb, "run-3"}));
    ASSERT_EQ(r.code, 0) << verb << ": " << r.err;
  }
  const Result list = cli(with(server, {"--json", "list"}));
  ASSERT_EQ(list.code, 0) << list.err;
  EXPECT_NE(list.out.find("\"run_id\":\"run-7\""), std::string::npos) << list.out;
  const auto q = server.requests();
  ASSERT_EQ(q.size(), 6u);
  EXPECT_EQ(q[0].pause().run_id(), "run-3");
  EXPECT_EQ(q[1].resume().run_id(), "run-3");
  EXPECT_EQ(q[2].stop().run_id(), "run-3");
  EXPECT_EQ(q[3].checkpoint().run_id(), "run-3");
  EXPECT_EQ(q[4].status().run_id(), "run-3");
  ASSERT_TRUE(q[5].has_status());
  EXPECT_EQ(q[5].status().run_id(), "");
}

TEST(ClientCommands, StatusOfAFailedRunExitsWith4) {
  FakeServer server([](const v1::Request&) {
    v1::Reply reply = ok_reply();
    v1::RunInfo* info = reply.add_runs();
    info->set_run_id("run-1");
    info->set_phase(v1::RUN_PHASE_FAILED);
    info->set_failure_reason("overlap too large");
    return reply;
  });
  const Result r = cli(with(server, {"status", "run-1"}));
  EXPECT_EQ(r.code, 4);
  EXPECT_NE(r.out.find("overlap too large"), std::string::npos);
}

TEST(ClientCommands, AnErrorReplyExitsWith1AndNamesTheField) {
  FakeServer server([](const v1::Request&) {
    v1::Reply reply;
    reply.set_ok(false);
    reply.mutable_error()->set_field("contact.mu");
    reply.mutable_error()->set_reason("must be >= 0");
    return reply;
  });
  const Result r = cli(with(server, {"start", "--preset", "standard"}));
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("contact.mu"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("must be >= 0"), std::string::npos) << r.err;
}

TEST(ClientCommands, AReplyWithoutOkIsAnError) {
  FakeServer server([](const v1::Request&) { return v1::Reply(); });
  EXPECT_EQ(cli(with(server, {"stop", "run-1"})).code, 1);
}

TEST(ClientCommands, NoServerExitsWith3WithinTheTimeout) {
  // A port nothing listens on: bind and close a socket to find one.
  std::string endpoint;
  {
    zmq::context_t context;
    zmq::socket_t probe(context, zmq::socket_type::router);
    probe.bind("tcp://127.0.0.1:*");
    endpoint = probe.get(zmq::sockopt::last_endpoint);
  }
  const auto t0 = Clock::now();
  const Result r = cli({"--commands", endpoint, "--timeout", "0.5", "status"});
  const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  EXPECT_EQ(r.code, 3);
  // It says where it looked, how long it waited and what to start.
  EXPECT_NE(r.err.find(endpoint), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("within 0.5 s"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("start it with: chuted --commands " + endpoint), std::string::npos) << r.err;
  EXPECT_LT(seconds, 2.0);
  EXPECT_NE(r.err.find(endpoint), std::string::npos) << r.err;
}

TEST(ClientCommands, BadUsageExitsWith2) {
  EXPECT_EQ(cli({}).code, 2);
  EXPECT_EQ(cli({"tilt", "run-1"}).code, 2);
  EXPECT_EQ(cli({"tilt", "run-1", "steep"}).code, 2);
  EXPECT_EQ(cli({"frobnicate"}).code, 2);
  EXPECT_EQ(cli({"record", "run-1"}).code, 2);  // -o missing
  EXPECT_EQ(cli({"record", "run-1", "-o", "x.h5", "--until", "never"}).code, 2);
  const Result help = cli({"tilt", "--help"});
  EXPECT_EQ(help.code, 0);
  EXPECT_NE(help.out.find("Exit codes"), std::string::npos);
}

// ---- protocol files ----

TEST(ClientProtocol, ParsesAGoodFile) {
  const auto steps = parse_protocol(
      "# cessation\n"
      "start preset=standard n=6000 theta=24\n"
      "\n"
      "wait steady            # comment\n"
      "record out.h5\n"
      "tilt 18 rate=2\n"
      "tilt 17\n"
      "wait 50 tau\n"
      "wait rest\n"
      "run 200 tau\n"
      "pause\nresume\ncheckpoint\n"
      "wait rest within 300 tau\n"
      "stop\n");
  ASSERT_EQ(steps.size(), 13u);
  using K = ProtocolStep::Kind;
  EXPECT_EQ(steps[0].kind, K::Start);
  EXPECT_EQ(steps[0].line, 2);
  EXPECT_EQ(steps[0].start.preset, "standard");
  EXPECT_EQ(*steps[0].start.n, 6000);
  EXPECT_DOUBLE_EQ(*steps[0].start.theta, 24);
  EXPECT_EQ(steps[1].kind, K::WaitState);
  EXPECT_EQ(steps[1].state, "steady");
  EXPECT_EQ(steps[1].line, 4);
  EXPECT_EQ(steps[2].kind, K::Record);
  EXPECT_EQ(steps[2].path, "out.h5");
  EXPECT_EQ(steps[3].kind, K::Tilt);
  EXPECT_DOUBLE_EQ(steps[3].theta, 18);
  EXPECT_DOUBLE_EQ(*steps[3].rate, 2);
  EXPECT_FALSE(steps[4].rate);
  EXPECT_EQ(steps[5].kind, K::WaitTime);
  EXPECT_DOUBLE_EQ(steps[5].duration, 50);
  EXPECT_EQ(steps[6].state, "rest");
  EXPECT_EQ(steps[7].kind, K::WaitTime);
  EXPECT_DOUBLE_EQ(steps[7].duration, 200);
  EXPECT_FALSE(steps[6].within);
  EXPECT_EQ(steps[11].kind, K::WaitState);
  EXPECT_EQ(steps[11].state, "rest");
  EXPECT_DOUBLE_EQ(*steps[11].within, 300);
  EXPECT_EQ(steps[12].kind, K::Stop);
  for (const char* bad :
       {"wait finished within 3 tau", "wait rest within -1 tau", "wait rest within 3", "wait rest for 3 tau"})
    EXPECT_THROW(parse_protocol(std::string("start\n") + bad + "\n"), ProtocolError) << bad;
  EXPECT_EQ(steps[11].line, 14);
}

TEST(ClientProtocol, EachSyntaxErrorNamesItsLine) {
  const std::vector<std::pair<std::string, int>> bad = {
      {"start\nfly 3\n", 2},
      {"tilt 18\n", 1},  // before start
      {"start\n\n# x\ntilt steep\n", 4},
      {"start\ntilt 18 speed=2\n", 2},
      {"start\ntilt 18 rate=-1\n", 2},
      {"start\ntilt\n", 2},
      {"start\nwait forever\n", 2},
      {"start\nwait 50 s\n", 2},
      {"start\nwait -5 tau\n", 2},
      {"start\nrun 200\n", 2},
      {"start colour=red\n", 1},
      {"start n=12.5\n", 1},
      {"start theta\n", 1},
      {"start\nrecord\n", 2},
      {"start\nrecord a.h5\nrecord b.h5\n", 3},
      {"start\nstart\n", 2},
      {"start\nstop now\n", 2},
  };
  for (const auto& [text, line] : bad) {
    try {
      parse_protocol(text);
      ADD_FAILURE() << "accepted: " << text;
    } catch (const ProtocolError& e) {
      EXPECT_EQ(e.line(), line) << text << " -> " << e.what();
      EXPECT_NE(std::string(e.what()).find("line " + std::to_string(line)), std::string::npos);
    }
  }
}

// The protocol file refuses a ramp rate by the rule the server checks it
// by (chute_proto/command_values.hpp), in the server's words, at its line.
TEST(ClientProtocol, ARampRateIsCheckedByTheServersRule) {
  for (const std::string rate : {"0", "-1", "-0.5"}) {
    try {
      parse_protocol("start\ntilt 18 rate=" + rate + "\n");
      ADD_FAILURE() << "accepted rate " << rate;
    } catch (const ProtocolError& e) {
      EXPECT_EQ(e.line(), 2);
      EXPECT_NE(std::string(e.what()).find(chute::proto::kRampRateRule), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("got " + rate), std::string::npos) << e.what();
    }
  }
  EXPECT_TRUE(chute::proto::is_ramp_rate(0.1));
  EXPECT_FALSE(chute::proto::is_ramp_rate(std::numeric_limits<double>::infinity()));
  EXPECT_FALSE(chute::proto::is_ramp_rate(std::numeric_limits<double>::quiet_NaN()));
}

TEST(ClientProtocol, ASyntaxErrorSendsNothing) {
  FakeServer server(standard_handler);
  const auto path = temp_path("bad.protocol");
  std::ofstream(path) << "start preset=standard\ntilt 18\nwiat steady\n";
  const Result r = cli(with(server, {"protocol", path.string()}));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("line 3"), std::string::npos) << r.err;
  EXPECT_TRUE(server.requests().empty());
  std::filesystem::remove(path);
}

// A run as the protocol runner sees it: held at step 0, 5000 steps further
// per Status poll up to its hold, steady from step 30000 on.
class FakeHeldRun {
 public:
  v1::Reply handle(const v1::Request& request) {
    std::lock_guard lock(mutex_);
    v1::Reply reply = standard_handler(request);
    if (request.has_start_run()) {
      EXPECT_TRUE(request.start_run().hold_at_start()) << "a protocol starts its run held";
      fill(reply.mutable_runs(0));
    }
    if (request.has_hold()) {
      hold_ = request.hold().has_step() ? request.hold().step() : -1;
      until_ = request.hold().until_flow_state();
    }
    if (request.has_status()) {
      // A hold with a step and the state: whichever comes first.
      const std::int64_t limit = until_ != v1::FLOW_STATE_STEADY ? hold_
                                 : hold_ < 0                     ? kSteadyFrom
                                                                 : std::min(hold_, kSteadyFrom);
      step_ = limit < 0 ? step_ + 5000 : std::min(limit, step_ + 5000);
      if (until_ == v1::FLOW_STATE_STEADY && step_ >= kSteadyFrom) {
        hold_ = step_;
        until_ = v1::FLOW_STATE_UNSPECIFIED;
      }
      fill(reply.mutable_runs(0));
    }
    if (request.has_at_step()) reply.set_effective_step(request.at_step());
    return reply;
  }
  static constexpr std::int64_t kSteadyFrom = 30000;

 private:
  void fill(v1::RunInfo* info) const {
    info->set_run_id("run-7");
    info->set_phase(v1::RUN_PHASE_RUNNING);
    info->set_step(step_);
    info->set_time(1e-4 * static_cast<double>(step_));
    info->mutable_scene()->set_time_step(1e-4);
    if (hold_ >= 0) info->set_hold_step(hold_);
    info->set_held(hold_ >= 0 && step_ >= hold_);
    info->set_hold_until_flow_state(until_);
    info->set_flow_state(step_ >= kSteadyFrom ? v1::FLOW_STATE_STEADY : v1::FLOW_STATE_ACCELERATING);
  }
  std::mutex mutex_;
  std::int64_t step_ = 0, hold_ = 0;
  v1::FlowState until_ = v1::FLOW_STATE_UNSPECIFIED;
};

TEST(ClientProtocol, RunsItsCommandsAsAScheduleOnTheRunsClock) {
  FakeHeldRun run;
  FakeServer server([&](const v1::Request& request) { return run.handle(request); });
  const auto path = temp_path("good.protocol");
  std::ofstream(path) << "start preset=standard n=500\nwait steady\ntilt 18 rate=2\nrun 1 tau\nstop\n";
  const Result r = cli(with(server, {"--quiet", "protocol", path.string()}));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out, "run-7\n");
  std::vector<v1::Request> sent;
  for (const auto& q : server.requests())
    if (!q.has_status()) sent.push_back(q);
  ASSERT_EQ(sent.size(), 5u);
  // wait steady: a hold until steady at the clock (0); the clock moves to
  // the step the run was held at, and every later command carries it.
  EXPECT_TRUE(sent[0].has_start_run());
  EXPECT_EQ(sent[1].hold().until_flow_state(), v1::FLOW_STATE_STEADY);
  EXPECT_EQ(sent[1].at_step(), 0);
  EXPECT_TRUE(sent[2].has_set_tilt());
  EXPECT_EQ(sent[2].at_step(), FakeHeldRun::kSteadyFrom);
  // run 1 tau: the hold moves 10000 steps on.
  EXPECT_EQ(sent[3].hold().step(), FakeHeldRun::kSteadyFrom + 10000);
  EXPECT_EQ(sent[3].at_step(), FakeHeldRun::kSteadyFrom);
  EXPECT_TRUE(sent[4].has_stop());
  EXPECT_EQ(sent[4].at_step(), FakeHeldRun::kSteadyFrom + 10000);
  EXPECT_EQ(sent[4].stop().run_id(), "run-7");
  std::filesystem::remove(path);
}

// wait steady within T tau: one hold with the step T on and the state; the
// clock moves to where the run was held, the state's step or that limit.
TEST(ClientProtocol, AWaitWithinALimitHoldsAtTheStateOrTheLimit) {
  for (const double within : {2.0, 5.0}) {
    FakeHeldRun run;
    FakeServer server([&](const v1::Request& request) { return run.handle(request); });
    const auto path = temp_path("within.protocol");
    std::ofstream(path) << "start preset=standard\nwait steady within " << within << " tau\nstop\n";
    const Result r = cli(with(server, {"--quiet", "protocol", path.string()}));
    ASSERT_EQ(r.code, 0) << r.err;
    std::vector<v1::Request> sent;
    for (const auto& q : server.requests())
      if (!q.has_status()) sent.push_back(q);
    ASSERT_EQ(sent.size(), 3u);
    EXPECT_EQ(sent[1].hold().until_flow_state(), v1::FLOW_STATE_STEADY);
    EXPECT_EQ(sent[1].hold().step(), std::llround(within * 1e4));
    ASSERT_TRUE(sent[2].has_stop());
    // Steady from 3 tau on: not within 2 tau (held at 2 tau), found within 5.
    EXPECT_EQ(sent[2].at_step(), within < 3.0 ? 20000 : FakeHeldRun::kSteadyFrom) << within;
    std::filesystem::remove(path);
  }
}

TEST(ClientProtocol, ReleasesTheHoldWhenItEndsWithoutAStop) {
  FakeHeldRun run;
  FakeServer server([&](const v1::Request& request) { return run.handle(request); });
  const auto path = temp_path("open.protocol");
  std::ofstream(path) << "start preset=standard\nrun 0.5 tau\ntilt 20\n";
  const Result r = cli(with(server, {"--quiet", "protocol", path.string()}));
  ASSERT_EQ(r.code, 0) << r.err;
  const v1::Request last = server.requests().back();
  ASSERT_TRUE(last.has_hold());
  EXPECT_FALSE(last.hold().has_step()) << "the last hold lets the run go on";
  EXPECT_EQ(last.at_step(), 5000);
  std::filesystem::remove(path);
}

TEST(ClientCampaign, ABadCampaignFileSendsNothing) {
  FakeServer server(standard_handler);
  const auto path = temp_path("bad.toml");
  std::ofstream(path)
      << "[campaign]\nname = \"c\"\n[[point]]\nname = \"a\"\nprotocol = \"run 1 tau\\ntilt x\\nstop\"\n";
  const Result r = cli(with(server, {"campaign", "run", path.string()}));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("bad.toml:5: point a: protocol line 2"), std::string::npos) << r.err;
  EXPECT_TRUE(server.requests().empty());
  std::filesystem::remove(path);
}

// `campaign plan --json` prints the points as chutectl reads them: grids
// expanded (the first varied field in name order changing slowest), each
// scene over the defaults, a fork's scene only what changes, the protocol's
// text; a tool that picks points reads this instead of expanding the file.
TEST(ClientCampaign, PlanPrintsTheExpandedPointsAsJson) {
  const auto path = temp_path("plan.toml");
  std::ofstream(path) << "[campaign]\nname = \"c\"\n"
                         "[defaults]\nscene = { preset = \"standard\", pile_count = 800 }\n"
                         "protocol = \"run 2 tau\\nstop\"\n"
                         "[[point]]\nname = \"flow\"\nrun_time = 5\n"
                         "[[grid]]\nname = \"t{tilt_deg}-s{seed}\"\nfrom = \"flow\"\nfrom_step = 100\n"
                         "vary = { tilt_deg = [20, 22], seed = [1, 2] }\n";
  const Result r = cli({"--json", "campaign", "plan", path.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  v1::CampaignPlan plan;
  ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(r.out, &plan).ok()) << r.out;
  EXPECT_EQ(plan.campaign(), "c");
  std::vector<std::string> names;
  for (const auto& p : plan.points()) names.push_back(p.name());
  EXPECT_EQ(names, (std::vector<std::string>{"flow", "t20-s1", "t22-s1", "t20-s2", "t22-s2"}));
  const v1::CampaignPlannedPoint& flow = plan.points(0);
  EXPECT_EQ(flow.scene().pile_count(), 800);
  EXPECT_EQ(flow.scene().preset(), "standard");
  EXPECT_EQ(flow.run_time(), 5.0);
  EXPECT_EQ(flow.protocol(), "run 2 tau\nstop");
  const v1::CampaignPlannedPoint& fork = plan.points(2);
  EXPECT_EQ(fork.from(), "flow");
  EXPECT_EQ(fork.from_step(), 100);
  EXPECT_FALSE(fork.has_run_time());
  EXPECT_EQ(fork.scene().tilt_deg(), 22.0);
  EXPECT_EQ(fork.scene().seed(), 1u);
  EXPECT_TRUE(fork.scene().preset().empty());  // a fork's scene holds only what changes
  EXPECT_FALSE(fork.scene().has_pile_count());
  const Result listed = cli({"campaign", "plan", path.string()});
  EXPECT_NE(listed.out.find("5 points"), std::string::npos) << listed.out;
  EXPECT_NE(listed.out.find("t22-s2  (forks flow)"), std::string::npos) << listed.out;
  std::filesystem::remove(path);
}

// ---- recording ----

TEST(ClientRecord, WritesTheStreamWithItsGapsAndScene) {
  FakeServer server(standard_handler, [] {
    FakeServer::Publication p;
    p.emplace_back("run-7/status", status_message(1, v1::RunStatus::STARTED));
    p.emplace_back("run-7/profile", message("profile", 1));
    p.emplace_back("run-7/profile", message("profile", 1));  // a late subscriber's re-send
    p.emplace_back("run-7/profile", message("profile", 2));
    p.emplace_back("run-7/profile", message("profile", 5));  // 3 and 4 lost
    for (std::uint64_t s = 1; s <= 6; ++s) p.emplace_back("run-7/trace", message("trace", s));
    p.emplace_back("run-7/command", message("command", 1));
    p.emplace_back("other/trace", message("trace", 1));  // another run: not ours
    p.emplace_back("run-7/status", status_message(2, v1::RunStatus::FINISHED));
    return p;
  });
  const auto path = temp_path("record.h5");
  const Result r = cli(with(server, {"record", "run-7", "-o", path.string()}));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("3-4"), std::string::npos) << r.err;  // the gap, on stderr
  const chute_files::h5::File file = chute_files::h5::open_file(path.string());
  EXPECT_EQ(shape(file, "/profiles/velocity_x"), (std::vector<hsize_t>{3, 4}));
  EXPECT_EQ(shape(file, "/profiles/stress_kinetic_xz"), (std::vector<hsize_t>{3, 4}));
  EXPECT_EQ(shape(file, "/profiles/stress_contact_yz"), (std::vector<hsize_t>{3, 0}));  // never sent
  EXPECT_EQ(shape(file, "/profiles/end_step"), std::vector<hsize_t>{3});
  EXPECT_EQ(shape(file, "/profiles/start_time"), std::vector<hsize_t>{3});
  EXPECT_EQ(read_all<std::uint64_t>(file, "/profiles/sequence", H5T_NATIVE_UINT64),
            (std::vector<std::uint64_t>{1, 2, 5}));
  EXPECT_EQ(read_all<double>(file, "/profiles/velocity_x", H5T_NATIVE_DOUBLE)[7], 4.5);
  EXPECT_EQ(shape(file, "/traces/kinetic_energy_per_particle"), std::vector<hsize_t>{6});
  EXPECT_EQ(shape(file, "/traces/mobile_count"), std::vector<hsize_t>{6});
  EXPECT_EQ(shape(file, "/traces/time"), std::vector<hsize_t>{6});
  // The tilt each sample's step integrated with, as sent; NaN where none was sent (never 0).
  const std::vector<double> tilts = read_all<double>(file, "/traces/tilt_deg", H5T_NATIVE_DOUBLE);
  ASSERT_EQ(tilts.size(), 6u);
  EXPECT_EQ(tilts[0], 23.5);
  EXPECT_EQ(tilts[4], 21.5);
  EXPECT_TRUE(std::isnan(tilts[5]));
  EXPECT_EQ(shape(file, "/profiles/min_tilt_deg"), std::vector<hsize_t>{3});
  EXPECT_EQ(shape(file, "/commands/request"), std::vector<hsize_t>{1});
  EXPECT_EQ(shape(file, "/status/event"), std::vector<hsize_t>{2});
  EXPECT_EQ(read_all<std::uint64_t>(file, "/gaps/profile", H5T_NATIVE_UINT64),
            (std::vector<std::uint64_t>{3, 4}));
  EXPECT_EQ(shape(file, "/gaps/trace"), (std::vector<hsize_t>{0, 2}));
  EXPECT_NE(chute_files::h5::read_string_dataset(file, "scene").find("\"pile_count\""), std::string::npos);
  EXPECT_EQ(chute_files::h5::read_string_attribute(file, "run_id"), "run-7");
  // Self-describing: units and a description on every dataset, the format on the root.
  std::vector<std::string> undescribed;
  const auto check = [](hid_t root, const char* name, const H5O_info_t* info, void* data) -> herr_t {
    if (info->type != H5O_TYPE_DATASET) return 0;
    const hid_t d = H5Dopen2(root, name, H5P_DEFAULT);
    if (H5Aexists(d, "units") <= 0 || H5Aexists(d, "description") <= 0)
      static_cast<std::vector<std::string>*>(data)->push_back(name);
    H5Dclose(d);
    return 0;
  };
  H5Ovisit2(file, H5_INDEX_NAME, H5_ITER_INC, check, &undescribed, H5O_INFO_BASIC);
  EXPECT_TRUE(undescribed.empty()) << undescribed.size() << " datasets without units, the first "
                                   << (undescribed.empty() ? "" : undescribed[0]);
  const hid_t temperature = H5Dopen2(file, "profiles/temperature_x", H5P_DEFAULT);
  EXPECT_EQ(chute_files::h5::read_string_attribute(temperature, "units"), "g d");
  EXPECT_NE(chute_files::h5::read_string_attribute(temperature, "description").find("T_x"),
            std::string::npos);
  H5Dclose(temperature);
  EXPECT_EQ(chute_files::h5::read_string_attribute(file, "format"), "chute-recording");
  EXPECT_FALSE(chute_files::h5::read_string_attribute(file, "project_version").empty());
  EXPECT_FALSE(chute_files::h5::read_string_attribute(file, "created").empty());
  // chutectl inspect tells what the file holds; a file that is none of ours exits 2.
  const Result summary = cli({"inspect", path.string()});
  EXPECT_EQ(summary.code, 0) << summary.err;
  EXPECT_NE(summary.out.find("recording of run-7"), std::string::npos) << summary.out;
  EXPECT_NE(summary.out.find("trace samples:   6"), std::string::npos) << summary.out;
  EXPECT_NE(summary.out.find("messages missed: 2 in 1 gap(s)"), std::string::npos) << summary.out;
  const auto not_ours = temp_path("not-ours.h5");
  std::ofstream(not_ours) << "text";
  const Result refused = cli({"inspect", not_ours.string()});
  EXPECT_EQ(refused.code, 2);
  EXPECT_NE(refused.err.find("not-ours.h5"), std::string::npos) << refused.err;
  std::filesystem::remove(not_ours);
  std::filesystem::remove(path);
}

// A recorder killed while it made a new file (kill -9 of a campaign client,
// found by the campaign soak) left a truncated file under the recording's
// name, which the continued campaign then failed to append to. The file is
// made under another name and takes the recording's once it is readable.
TEST(ClientRecord, ANewRecordingTakesItsNameOnlyOnceItIsReadable) {
  const auto path = temp_path("record-made.h5");
  const std::filesystem::path part = path.string() + ".part";
  std::filesystem::remove(path);
  {
    Recorder recorder(path.string());
    EXPECT_FALSE(std::filesystem::exists(path)) << "named before it is readable";
    EXPECT_TRUE(std::filesystem::exists(part));
    recorder.set_run("run-7", "{}");
    EXPECT_TRUE(std::filesystem::exists(path));
    EXPECT_FALSE(std::filesystem::exists(part));
    recorder.close();
  }
  Recorder continued(path.string(), true);  // and it can be continued
  continued.close();
  std::filesystem::remove(path);
}

// The run's last messages, its end status among them, lost on the way (a
// connection reset, a partition): the recorder, finding the stream quiet,
// asks where the run is and takes the server's latest messages, so it ends
// and marks what it missed, instead of waiting for ever.
TEST(ClientRecord, AQuietStreamAsksForTheLatestAndALostEndIsRecovered) {
  std::atomic<int> statuses{0};
  FakeServer server(
      [&](const v1::Request& request) {
        v1::Reply reply = standard_handler(request);
        if (!request.has_status() || statuses.fetch_add(1) == 0) return reply;  // first: running, nothing yet
        reply.mutable_runs(0)->set_phase(v1::RUN_PHASE_STOPPED);
        reply.mutable_runs(0)->set_step(900);
        if (request.status().latest()) {
          reply.add_latest_messages(message("trace", 9).SerializeAsString());
          v1::StreamMessage stopped = status_message(4, v1::RunStatus::STOPPED);
          stopped.mutable_header()->set_step(900);  // the run's last step, as its trace 9's
          reply.add_latest_messages(stopped.SerializeAsString());
        }
        return reply;
      },
      [] {
        FakeServer::Publication p;
        p.emplace_back("run-7/status", status_message(1, v1::RunStatus::STARTED));
        for (std::uint64_t s = 1; s <= 3; ++s) p.emplace_back("run-7/trace", message("trace", s));
        return p;  // and nothing more: traces 4-8, statuses 2-3 and the STOPPED are lost
      });
  const auto path = temp_path("record-lost-end.h5");
  const auto started = std::chrono::steady_clock::now();
  const Result r = cli(with(server, {"record", "run-7", "-o", path.string()}));
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_LT(std::chrono::steady_clock::now() - started, std::chrono::seconds(20));
  const chute_files::h5::File file = chute_files::h5::open_file(path.string());
  EXPECT_EQ(read_all<std::uint64_t>(file, "/traces/sequence", H5T_NATIVE_UINT64),
            (std::vector<std::uint64_t>{1, 2, 3, 9}));
  EXPECT_EQ(read_all<std::uint64_t>(file, "/gaps/trace", H5T_NATIVE_UINT64),
            (std::vector<std::uint64_t>{4, 8}));
  EXPECT_EQ(read_all<std::uint64_t>(file, "/gaps/status", H5T_NATIVE_UINT64),
            (std::vector<std::uint64_t>{2, 3}));
  const std::vector<std::int32_t> events = read_all<std::int32_t>(file, "/status/event", H5T_NATIVE_INT32);
  ASSERT_FALSE(events.empty());
  EXPECT_EQ(events.back(), v1::RunStatus::STOPPED);
  std::filesystem::remove(path);
}

// chutectl inspect reads checkpoints and snapshot series without the engine
// (from the layout chute_io writes): the numbers it prints are the state's.
TEST(ClientInspect, SummarisesACheckpointAndASnapshotSeries) {
  SceneSpec spec = chute::testing::small_pile(120, 6.0, 5.0);
  spec.tilt_deg = 21.5;
  Simulation sim = build_scene(spec);
  sim.run(300);
  const auto checkpoint = temp_path("inspect.chk.h5");
  chute_io::write_checkpoint(checkpoint.string(), sim.state(), {});
  const Result c = cli({"inspect", checkpoint.string()});
  ASSERT_EQ(c.code, 0) << c.err;
  const SimulationState s = sim.state();
  EXPECT_NE(c.out.find("checkpoint at step 300 "), std::string::npos) << c.out;
  EXPECT_NE(c.out.find("tilt 21.5 deg"), std::string::npos) << c.out;
  EXPECT_NE(c.out.find("120 mobile, " + std::to_string(s.particles.fixed_count) + " fixed"),
            std::string::npos)
      << c.out;
  EXPECT_NE(c.out.find("box:        6 x 5 d"), std::string::npos) << c.out;
  EXPECT_NE(c.out.find("contacts:   " + std::to_string(s.contacts.size()) + " with"), std::string::npos)
      << c.out;

  const auto stem = temp_path("inspect-snapshots");
  {
    chute_io::SnapshotSeries series(stem.string());
    series.write(sim);
    sim.run(10);
    series.write(sim);
    series.close();
  }
  const Result n = cli({"inspect", stem.string() + ".h5"});
  ASSERT_EQ(n.code, 0) << n.err;
  EXPECT_NE(n.out.find("snapshot series: 2 snapshot(s)"), std::string::npos) << n.out;
  std::filesystem::remove(checkpoint);
  std::filesystem::remove(stem.string() + ".h5");
  std::filesystem::remove(stem.string() + ".xmf");
}

TEST(ClientRecord, AKilledRecorderLeavesAReadableFile) {
  const auto path = temp_path("killed.h5");
  int pipe_fds[2];
  ASSERT_EQ(pipe(pipe_fds), 0);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    close(pipe_fds[0]);
    Recorder recorder(path.string());
    recorder.set_run("run-7", "{}");
    GapTracker tracker;
    for (std::uint64_t s = 1;; ++s) {
      for (const char* kind : {"profile", "trace"}) {
        Received r{kind, message(kind, s * 2, 40), std::nullopt};  // every other one: gaps
        tracker.accept(kind, s * 2, &r.gap);
        recorder.write(r);
      }
      const char tick = 'x';
      if (write(pipe_fds[1], &tick, 1) != 1) _exit(1);
    }
  }
  close(pipe_fds[1]);
  char tick;
  int written = 0;
  while (written < 50 && read(pipe_fds[0], &tick, 1) == 1) ++written;
  kill(child, SIGKILL);
  int status = 0;
  waitpid(child, &status, 0);
  close(pipe_fds[0]);
  ASSERT_TRUE(WIFSIGNALED(status));
  ASSERT_EQ(written, 50);

  {
    // HDF5 writes each dataset's extent separately, so a kill inside a flush
    // may leave the newest row in some datasets of a group only: a row is
    // complete when all of them have it, and there is at most one other.
    const chute_files::h5::File file = chute_files::h5::open_file(path.string());
    const std::size_t frames = complete_rows(chute_files::h5::open_group(file, "profiles"));
    EXPECT_GE(frames, 50u);
    EXPECT_EQ(shape(file, "/profiles/z").at(1), 40u);
    for (const char* field :
         {"z", "velocity_x", "volume_fraction", "stress_kinetic_xz", "end_step", "sequence"}) {
      const hsize_t rows = shape(file, std::string("/profiles/") + field).at(0);
      EXPECT_TRUE(rows == frames || rows == frames + 1)
          << field << ": " << rows << " rows, " << frames << " complete";
    }
    const std::size_t traces = complete_rows(chute_files::h5::open_group(file, "traces"));
    EXPECT_GE(traces, 50u);
    EXPECT_GE(shape(file, "/gaps/profile").at(0), 49u);
    const auto v = read_all<double>(file, "/profiles/velocity_x", H5T_NATIVE_DOUBLE);
    EXPECT_GE(v.size(), frames * 40);
    EXPECT_DOUBLE_EQ(v.at(frames * 40 - 1), 39 * 1.5);
    // chutectl inspect counts the complete rows.
    const Result summary = cli({"inspect", path.string()});
    EXPECT_EQ(summary.code, 0) << summary.err;
    EXPECT_NE(summary.out.find("profile frames:  " + std::to_string(frames) + " "), std::string::npos)
        << summary.out;
  }
  // Appending to it first drops an incomplete row, so the next frame lines
  // up in every dataset.
  std::size_t frames = 0;
  {
    const chute_files::h5::File file = chute_files::h5::open_file(path.string());
    frames = complete_rows(chute_files::h5::open_group(file, "profiles"));
  }
  {
    Recorder recorder(path.string(), true);
    recorder.write(Received{"profile", message("profile", 1000, 40), std::nullopt});
    recorder.close();
  }
  const chute_files::h5::File file = chute_files::h5::open_file(path.string());
  for (const char* field : {"z", "velocity_x", "volume_fraction", "end_step", "sequence", "step"})
    EXPECT_EQ(shape(file, std::string("/profiles/") + field).at(0), frames + 1) << field;
  EXPECT_EQ(read_all<std::uint64_t>(file, "/profiles/sequence", H5T_NATIVE_UINT64).at(frames), 1000u);
  std::filesystem::remove(path);
}

// What a kill inside an HDF5 flush can leave (see complete_rows), made by
// hand: one dataset of the profiles holds a row the others do not.
TEST(ClientRecord, AnIncompleteRowIsNotCountedAndAnAppendDropsIt) {
  const auto path = temp_path("incomplete.h5");
  {
    Recorder recorder(path.string());
    recorder.set_run("run-7", "{}");
    for (std::uint64_t s = 1; s <= 3; ++s)
      recorder.write(Received{"profile", message("profile", s, 40), std::nullopt});
  }
  {
    const chute_files::h5::File file = chute_files::h5::open_file(path.string(), true);
    const chute_files::h5::Dataset d(H5Dopen2(file, "profiles/velocity_x", H5P_DEFAULT), "open");
    const hsize_t extent[2] = {4, 40};
    ASSERT_GE(H5Dset_extent(d, extent), 0);
  }
  const Result summary = cli({"inspect", path.string()});
  EXPECT_EQ(summary.code, 0) << summary.err;
  EXPECT_NE(summary.out.find("profile frames:  3  steps"), std::string::npos) << summary.out;
  {
    Recorder recorder(path.string(), true);
    recorder.write(Received{"profile", message("profile", 4, 40), std::nullopt});
  }
  const chute_files::h5::File file = chute_files::h5::open_file(path.string());
  EXPECT_EQ(shape(file, "/profiles/velocity_x").at(0), 4u);
  EXPECT_EQ(shape(file, "/profiles/sequence").at(0), 4u);
  EXPECT_EQ(read_all<std::uint64_t>(file, "/profiles/sequence", H5T_NATIVE_UINT64),
            (std::vector<std::uint64_t>{1, 2, 3, 4}));
  std::filesystem::remove(path);
}

// A recording begun before the traces carried the tilt (its columns
// removed here) is continued: the new columns are made, NaN for the rows
// already there, and nothing that was there is lost.
TEST(ClientRecord, ARecordingOfAnOlderFormatIsContinuedWithTheNewColumns) {
  const auto path = temp_path("older.h5");
  {
    Recorder recorder(path.string());
    recorder.set_run("run-7", "{}");
    for (std::uint64_t s = 1; s <= 2; ++s) {
      recorder.write(Received{"trace", message("trace", s), std::nullopt});
      recorder.write(Received{"profile", message("profile", s), std::nullopt});
    }
  }
  {
    const chute_files::h5::File file = chute_files::h5::open_file(path.string(), true);
    for (const char* name : {"traces/tilt_deg", "profiles/min_tilt_deg", "profiles/max_tilt_deg"})
      ASSERT_GE(H5Ldelete(file, name, H5P_DEFAULT), 0) << name;
  }
  {
    Recorder recorder(path.string(), true);
    recorder.write(Received{"trace", message("trace", 3), std::nullopt});
    recorder.write(Received{"profile", message("profile", 3), std::nullopt});
  }
  const chute_files::h5::File file = chute_files::h5::open_file(path.string());
  const std::vector<double> tilts = read_all<double>(file, "/traces/tilt_deg", H5T_NATIVE_DOUBLE);
  ASSERT_EQ(tilts.size(), 3u);
  EXPECT_TRUE(std::isnan(tilts[0]) && std::isnan(tilts[1]));
  EXPECT_EQ(tilts[2], 22.5);
  EXPECT_EQ(shape(file, "/profiles/min_tilt_deg"), std::vector<hsize_t>{3});
  EXPECT_EQ(read_all<std::uint64_t>(file, "/traces/sequence", H5T_NATIVE_UINT64),
            (std::vector<std::uint64_t>{1, 2, 3}));
  std::filesystem::remove(path);
}

// A 0.5-d binned frame of a pile 50 d high in a frame 80 d tall, with
// v_x rising to the top as in a flow.
v1::StreamMessage tall_frame() {
  v1::StreamMessage m;
  v1::ProfileFrame* f = m.mutable_profile();
  f->set_start_time(10.0);
  f->set_end_time(10.25);
  for (int i = 0; i < 160; ++i) {
    const double z = 0.25 + 0.5 * i;
    f->add_z(z);
    f->add_volume_fraction(z < 50.0 ? 0.58 : 0.0);
    f->add_velocity_x(z < 50.0 ? 0.02 * z : 0.0);
  }
  return m;
}

std::vector<std::string> lines_of(const std::string& screen) {
  std::vector<std::string> lines;
  std::istringstream in(screen);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

// Columns as a terminal counts them: each UTF-8 sparkline block is one.
std::size_t columns(const std::string& line) {
  return static_cast<std::size_t>(std::count_if(
      line.begin(), line.end(), [](char c) { return (static_cast<unsigned char>(c) & 0xC0) != 0x80; }));
}

// The header's tilt is the one the run applied, from each trace (a ramp
// moves it), and a change of flow state shows as the state, not as the
// bare event name.
TEST(ClientWatch, TheHeaderFollowsTheTiltTheTracesCarry) {
  FakeServer server(standard_handler, [] {
    FakeServer::Publication p;
    p.emplace_back("run-7/status", status_message(1, v1::RunStatus::STARTED));
    for (std::uint64_t s = 1; s <= 5; ++s) p.emplace_back("run-7/trace", message("trace", s));
    p.emplace_back("run-7/status", status_message(2, v1::RunStatus::FLOW_STATE));
    p.emplace_back("run-7/status", status_message(3, v1::RunStatus::FINISHED));
    return p;
  });
  const Result r = cli(with(server, {"watch", "run-7"}));
  ASSERT_EQ(r.code, 0) << r.err;
  const std::size_t last = r.out.rfind("\x1b[H\x1b[2J");
  ASSERT_NE(last, std::string::npos);
  const std::string before_end = r.out.substr(r.out.rfind("\x1b[H\x1b[2J", last - 1));
  EXPECT_NE(before_end.find("tilt 21.5 deg  STEADY"), std::string::npos) << before_end.substr(0, 100);
  EXPECT_EQ(r.out.find("FLOW_STATE"), std::string::npos);
}

TEST(ClientWatch, FitsAnEightyByTwentyFourTerminalAndStopsAtThePilesTop) {
  const v1::StreamMessage frame = tall_frame();
  std::deque<double> kinetic;
  for (std::size_t i = 0; i < kWatchSparkline; ++i) kinetic.push_back(0.1 * static_cast<double>(i % 9));
  WatchHeader header{"run-7", 4000, 10.25, 24.0, "STEADY", ""};
  const std::vector<std::string> lines = lines_of(render_watch(header, &frame, kinetic));
  EXPECT_LE(lines.size(), static_cast<std::size_t>(kWatchLines));
  for (const std::string& line : lines)
    EXPECT_LE(columns(line), static_cast<std::size_t>(kWatchColumns)) << line;
  EXPECT_EQ(lines[0].rfind("run run-7  step 4000  t 10.25 tau  tilt 24 deg  STEADY", 0), 0u) << lines[0];
  // Rows up to the pile's top (50 d and a bin), not the frame's 80 d.
  const ProfileRows rows = fit_rows(frame.profile(), kWatchProfileRows);
  EXPECT_LE(rows.z.size(), static_cast<std::size_t>(kWatchProfileRows));
  EXPECT_LT(rows.z.back(), 51.0);
  EXPECT_GT(rows.z.back(), 45.0);
  EXPECT_EQ(rows.bins_per_row, 7);  // 101 bins (100 in the pile and one above) in at most 16 rows
  // The fastest row's v_x bar is full, the sparkline has its lowest and highest block.
  const std::string screen = render_watch(header, &frame, kinetic);
  EXPECT_NE(screen.find("|########################"), std::string::npos);
  EXPECT_NE(screen.find("\u2581"), std::string::npos);
  EXPECT_NE(screen.find("\u2588"), std::string::npos);
  // Without a status yet the tilt is unknown, and without a profile the screen says so.
  WatchHeader unknown{"run-8", 0, 0.0, std::nullopt, "UNSPECIFIED", ""};
  const std::string empty = render_watch(unknown, nullptr, {});
  EXPECT_NE(empty.find("tilt ?"), std::string::npos);
  EXPECT_NE(empty.find("(no profile yet)"), std::string::npos);
}

}  // namespace
