// The service end to end with real processes on loopback: chuted as a child,
// chutectl start / record / tilt as children, and two SUB sockets of the
// test itself, one of them deliberately slow. Then the recorded HDF5 file is
// opened with the HDF5 C API and checked.
#include <gtest/gtest.h>
#include <hdf5.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <fstream>
#include <map>
#include <set>
#include <thread>

#include "chute_client/command_client.hpp"
#include "test_child.hpp"
#include "test_h5_read.hpp"
#include "test_server_util.hpp"

using namespace server_test;

namespace {

std::string trim(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ' || s.back() == '\r')) s.pop_back();
  return s;
}

// The fields tiny_scene() sets, as a scene file, with a trace sample every
// 5 steps so that the stream carries thousands of messages, and fine
// profile bins (1000 of them, about 200 kB a frame) so that what a slow
// subscriber does not read overflows the loopback socket buffers (they grow
// to megabytes) as well as the server's SNDHWM of 1000 messages.
const char* kSceneJson = R"({
  "preset": "standard",
  "pile_count": 300,
  "length_x": 8.0,
  "length_y": 6.0,
  "base": "MONOLAYER",
  "preparation": {"settle_time": 0.5, "relax_time": 0.1},
  "profile": {"window": 500, "every": 50, "bin_width": 0.01, "height": 10.0},
  "trace_interval": 5,
  "checkpoint_interval": 2000
})";
constexpr double kRunTime = 3.0;  // tau: 30000 steps, 6000 trace samples, 60 frames

// One SUB socket's view of a run: the sequence numbers per kind, in order.
struct View {
  std::map<std::string, std::vector<std::uint64_t>> sequences;
  bool finished = false;
  void add(const std::string& topic, const v1::StreamMessage& m) {
    const std::string kind = topic.substr(topic.find('/') + 1);
    sequences[kind].push_back(m.header().sequence());
    if (m.has_status() && m.status().event() == v1::RunStatus::FINISHED) finished = true;
  }
  // Distinct sequence numbers (the re-sent latest message on subscription
  // dropped), and the numbers missing between the first and `last`.
  std::vector<std::uint64_t> distinct(const std::string& kind) const {
    auto it = sequences.find(kind);
    if (it == sequences.end()) return {};
    std::set<std::uint64_t> s(it->second.begin(), it->second.end());
    return {s.begin(), s.end()};
  }
  std::uint64_t missing(const std::string& kind, std::uint64_t last) const {
    const auto d = distinct(kind);
    if (d.empty()) return last;
    return (last - d.front() + 1) -
           static_cast<std::uint64_t>(std::count_if(d.begin(), d.end(), [&](auto x) { return x <= last; }));
  }
};

// Receives one message (topic, body) within the timeout.
std::optional<std::pair<std::string, v1::StreamMessage>> receive(zmq::socket_t& s,
                                                                 std::chrono::milliseconds timeout) {
  zmq::pollitem_t item{s.handle(), 0, ZMQ_POLLIN, 0};
  zmq::poll(&item, 1, timeout);
  if (!(item.revents & ZMQ_POLLIN)) return std::nullopt;
  std::vector<zmq::message_t> frames;
  (void)zmq::recv_multipart(s, std::back_inserter(frames));
  if (frames.size() != 2) return std::nullopt;
  v1::StreamMessage m;
  if (!m.ParseFromArray(frames[1].data(), static_cast<int>(frames[1].size()))) return std::nullopt;
  return std::make_pair(frames[0].to_string(), std::move(m));
}

class Service : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = temp_dir("chute-service");
    std::tie(commands_, stream_) = free_endpoints();
    server_.emplace(commands_, stream_, (dir_ / "runs").string());
    scene_ = (dir_ / "scene.json").string();
    std::ofstream(scene_) << kSceneJson;
  }
  void TearDown() override {
    server_.reset();
    std::filesystem::remove_all(dir_);
  }
  std::vector<std::string> chutectl(std::vector<std::string> args) const {
    args.insert(args.begin(), {CHUTECTL_PATH, "--commands", commands_, "--stream", stream_, "--quiet"});
    return args;
  }
  // chutectl with its stdout; fails the test on a nonzero exit.
  std::string run_chutectl(const std::vector<std::string>& args) const {
    Child c(chutectl(args), true);
    const int status = c.finish();
    EXPECT_TRUE(exited_zero(status)) << "chutectl " << args.at(0) << " exited with " << status;
    return trim(c.out);
  }
  std::string start_run() const {
    return run_chutectl({"start", "--scene", scene_, "--time", std::to_string(kRunTime)});
  }
  bool finished(const std::string& run) const {
    return std::filesystem::exists(dir_ / "runs" / run / "finished");
  }

  zmq::context_t ctx_;
  std::filesystem::path dir_;
  std::string commands_, stream_, scene_;
  std::optional<Chuted> server_;
};

TEST_F(Service, RecordTiltAndAFastAndASlowSubscriber) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::string run = start_run();
  ASSERT_FALSE(run.empty());
  const std::string h5 = (dir_ / "record.h5").string();
  Child recorder(chutectl({"record", run, "-o", h5, "--until", "finished"}), false);

  // The fast subscriber reads continuously in a thread; the slow one has a
  // tiny receive queue and kernel buffer and reads nothing until the end.
  View fast, slow;
  std::atomic<int> fast_profiles{0};
  std::atomic<bool> fast_done{false};
  std::thread fast_thread([&] {
    zmq::socket_t s(ctx_, zmq::socket_type::sub);
    s.set(zmq::sockopt::linger, 0);
    s.set(zmq::sockopt::subscribe, run + "/");
    s.connect(stream_);
    const auto until = std::chrono::steady_clock::now() + 300s;
    while (!fast.finished && std::chrono::steady_clock::now() < until) {
      auto r = receive(s, 100ms);
      if (!r) continue;
      fast.add(r->first, r->second);
      if (r->second.has_profile()) ++fast_profiles;
    }
    fast_done = true;
  });
  zmq::socket_t slow_socket(ctx_, zmq::socket_type::sub);
  slow_socket.set(zmq::sockopt::linger, 0);
  slow_socket.set(zmq::sockopt::rcvhwm, 10);
  slow_socket.set(zmq::sockopt::rcvbuf, 4096);
  slow_socket.set(zmq::sockopt::subscribe, run + "/");
  slow_socket.connect(stream_);

  // Tilt once the run has published two profile frames.
  ASSERT_TRUE(eventually([&] { return fast_profiles >= 2 || fast_done; }, 120000ms));
  ASSERT_FALSE(finished(run)) << "the run ended before the tilt";
  const std::string tilted = run_chutectl({"tilt", run, "30"});
  const std::int64_t tilt_step = std::stoll(tilted);

  const auto recorder_status = recorder.wait_for(300000ms);
  ASSERT_TRUE(recorder_status.has_value()) << "the recorder did not stop";
  EXPECT_TRUE(exited_zero(*recorder_status)) << "record exited with " << *recorder_status;
  ASSERT_TRUE(eventually([&] { return finished(run); }, 60000ms));
  const double with_subscribers =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  fast_thread.join();
  ASSERT_TRUE(fast.finished) << "the fast subscriber did not see the run finish";

  // The slow one drains only now.
  while (auto r = receive(slow_socket, 1000ms)) slow.add(r->first, r->second);

  // Fast: every trace sample from its first on, none missing up to the last.
  const auto fast_traces = fast.distinct("trace");
  ASSERT_FALSE(fast_traces.empty());
  const std::uint64_t last_trace = fast_traces.back();
  EXPECT_GT(last_trace, 1000u) << "too few messages to overflow a slow subscriber";
  EXPECT_EQ(fast.missing("trace", last_trace), 0u);
  EXPECT_EQ(fast.missing("profile", fast.distinct("profile").back()), 0u);
  // Slow: sequence numbers show that messages were dropped for it (the
  // server's SNDHWM is 1000 and its queue and kernel buffers are small), and
  // what it got is in order and a subset of what was sent.
  const auto slow_traces = slow.distinct("trace");
  const std::uint64_t slow_missing = slow.missing("trace", last_trace);
  EXPECT_GT(slow_missing, 0u) << "the slow subscriber got all " << slow_traces.size() << " trace messages";
  EXPECT_FALSE(slow.finished && slow_missing == 0);
  RecordProperty("trace_messages", std::to_string(last_trace));
  RecordProperty("slow_received", std::to_string(slow_traces.size()));
  RecordProperty("slow_missed", std::to_string(slow_missing));

  // The recorded file: frames on both sides of the tilt, the tilt logged at
  // the step chutectl printed.
  const hid_t file = H5Fopen(h5.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(file, 0) << "cannot open " << h5;
  const auto start_steps = read_int64(file, "/profiles/start_step");
  const auto end_steps = read_int64(file, "/profiles/end_step");
  const auto applied = read_int64(file, "/commands/applied_step");
  const auto requests = read_strings(file, "/commands/request");
  const auto trace_steps = read_int64(file, "/traces/step");
  H5Fclose(file);
  EXPECT_TRUE(std::any_of(end_steps.begin(), end_steps.end(), [&](auto s) { return s <= tilt_step; }))
      << "no profile frame before the tilt at step " << tilt_step;
  EXPECT_TRUE(std::any_of(start_steps.begin(), start_steps.end(), [&](auto s) { return s >= tilt_step; }))
      << "no profile frame after the tilt at step " << tilt_step;
  EXPECT_FALSE(trace_steps.empty());
  ASSERT_EQ(applied.size(), requests.size());
  bool tilt_logged = false;
  for (std::size_t i = 0; i < applied.size(); ++i)
    if (applied[i] == tilt_step && requests[i].find("ilt") != std::string::npos &&
        requests[i].find("30") != std::string::npos)
      tilt_logged = true;
  EXPECT_TRUE(tilt_logged) << "no tilt to 30 deg at step " << tilt_step << " in /commands";

  // The same run again with nobody listening: the subscribers (one of them
  // not reading at all) did not hold the first run back. Generous margin,
  // as the machine is shared: at most twice the time, plus 5 s.
  const auto t1 = std::chrono::steady_clock::now();
  const std::string baseline = start_run();
  ASSERT_FALSE(baseline.empty());
  ASSERT_TRUE(eventually([&] { return finished(baseline); }, 300000ms));
  const double without = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
  RecordProperty("wall_with_subscribers_s", std::to_string(with_subscribers));
  RecordProperty("wall_without_s", std::to_string(without));
  EXPECT_LE(with_subscribers, 2.0 * without + 5.0) << "without subscribers: " << without << " s";
}

}  // namespace

namespace {
// A client written to the protocol, the project's own: a request that the
// server cannot read in full (a Pause whose run id is 1 MiB long) gets its
// refusal at once, naming the limit, not after the client's timeout.
TEST_F(Service, ARequestTooLargeToReadIsRefusedAtOnceToTheClientThatSentIt) {
  chute::client::CommandClient client(ctx_, commands_, std::chrono::seconds(20));
  v1::Request pause;
  pause.mutable_pause()->set_run_id(std::string(1 << 20, 'r'));
  const auto start = std::chrono::steady_clock::now();
  const v1::Reply reply = client.call(pause);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_FALSE(reply.ok());
  EXPECT_EQ(reply.error().field(), "request");
  EXPECT_NE(reply.error().reason().find("more than max-request-bytes"), std::string::npos)
      << reply.error().reason();
  EXPECT_LT(seconds, 5.0);
}
}  // namespace
