// The dispatcher without a transport: what the server answers to each kind
// of request, its admission and its queue of runs, with the clients' side
// and the runs' way out replaced by recorders (links.hpp). No socket is
// made here; the same requests over ZeroMQ are test_server's.
#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <memory>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include "chuted/dispatcher.hpp"
#include "service_requests.hpp"

using namespace server_test;
using chute::server::Dispatcher;
using chute::server::ServerOptions;

namespace {

struct RecordedClients : chute::server::Clients {
  std::vector<std::pair<std::string, v1::Reply>> replies;
  std::vector<std::string> latest;  // what latest_messages hands out
  std::string asked_prefix;
  void reply(const std::string& identity, const v1::Reply& r) override { replies.emplace_back(identity, r); }
  std::vector<std::string> latest_messages(const std::string& prefix) override {
    asked_prefix = prefix;
    return latest;
  }
  const v1::Reply& last() const { return replies.back().second; }
};

// The runs' threads write here; the test reads under the mutex.
struct RecordedLinks : chute::server::RunLinks {
  std::mutex mutex;
  std::vector<v1::StreamMessage> stream;
  std::vector<std::pair<std::string, v1::Reply>> replies;
  std::atomic<int> made{0};

  struct Output : chute::server::RunOutput {
    explicit Output(RecordedLinks& l) : links(l) {}
    RecordedLinks& links;
    void stream(v1::StreamMessage& m) override {
      std::lock_guard lock(links.mutex);
      links.stream.push_back(m);
    }
    void reply(const std::string& identity, const v1::Reply& r) override {
      std::lock_guard lock(links.mutex);
      links.replies.emplace_back(identity, r);
    }
  };
  std::unique_ptr<chute::server::RunOutput> output_for(const std::string&) override {
    return std::make_unique<Output>(*this);
  }
  std::function<void()> made_signal() override {
    return [this] { ++made; };
  }
  bool saw_status(const std::string& run_id, v1::RunStatus::Event event) {
    std::lock_guard lock(mutex);
    for (const auto& m : stream)
      if (m.header().run_id() == run_id && m.has_status() && m.status().event() == event) return true;
    return false;
  }
};

class DispatcherTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = temp_dir("chuted-dispatcher");
    options_.run_dir = (dir_ / "runs").string();
    options_.max_runs = 1;
  }
  void TearDown() override {
    dispatcher_.reset();
    std::filesystem::remove_all(dir_);
  }
  Dispatcher& dispatcher(std::set<std::string> admins = {}) {
    if (!dispatcher_)
      dispatcher_ = std::make_unique<Dispatcher>(options_, std::move(admins), clients_, links_);
    return *dispatcher_;
  }
  v1::Reply send(v1::Request request, std::uint64_t id, const std::string& user = "") {
    request.set_request_id(id);
    const std::size_t before = clients_.replies.size();
    dispatcher().handle("client-" + std::to_string(id), request, user);
    EXPECT_EQ(clients_.replies.size(), before + 1) << "one reply to request " << id;
    if (clients_.replies.size() == before) return {};
    EXPECT_EQ(clients_.replies.back().first, "client-" + std::to_string(id));
    EXPECT_EQ(clients_.last().request_id(), id);
    return clients_.last();
  }
  static v1::Request status(const std::string& run_id = "", bool latest = false) {
    v1::Request r;
    r.mutable_status()->set_run_id(run_id);
    r.mutable_status()->set_latest(latest);
    return r;
  }
  static v1::Request stop(const std::string& run_id) {
    v1::Request r;
    r.mutable_stop()->set_run_id(run_id);
    return r;
  }

  std::filesystem::path dir_;
  ServerOptions options_;
  RecordedClients clients_;
  RecordedLinks links_;
  std::unique_ptr<Dispatcher> dispatcher_;
};

TEST_F(DispatcherTest, StatusOfAnEmptyServerListsNoRunsAndRefusesAnUnknownOne) {
  const v1::Reply all = send(status(), 1);
  EXPECT_TRUE(all.ok());
  EXPECT_EQ(all.runs_size(), 0);
  const v1::Reply one = send(status("run-9"), 2);
  EXPECT_FALSE(one.ok());
  EXPECT_EQ(one.error().field(), "status.run_id");
  EXPECT_EQ(one.error().reason(), "no run run-9 on this server");
}

TEST_F(DispatcherTest, ARequestThatFailsItsCheckIsRefusedNamingTheField) {
  const v1::Reply tilt = send(tilt_request("run-1", 95.0), 3);
  EXPECT_FALSE(tilt.ok());
  EXPECT_EQ(tilt.error().field(), "set_tilt.tilt_deg");
  EXPECT_NE(tilt.error().reason().find("[0, 90)"), std::string::npos) << tilt.error().reason();
  v1::Request ramp = tilt_request("run-1", 20.0);
  ramp.mutable_set_tilt()->set_ramp_rate_deg_per_tau(-1.0);
  const v1::Reply refused = send(ramp, 4);
  EXPECT_EQ(refused.error().field(), "set_tilt.ramp_rate_deg_per_tau");
  EXPECT_EQ(refused.error().reason(), "must be a positive rate in deg/tau, got -1");
}

TEST_F(DispatcherTest, ACommandToAnUnknownRunIsRefusedNamingItsRunIdField) {
  v1::Request pause;
  pause.mutable_pause()->set_run_id("run-3");
  const v1::Reply reply = send(pause, 5);
  EXPECT_FALSE(reply.ok());
  EXPECT_EQ(reply.error().field(), "pause.run_id");
  EXPECT_EQ(reply.error().reason(), "no run run-3 on this server");
}

TEST_F(DispatcherTest, ShutdownNeedsAnAdministratorKeyAndIsAnsweredOnceTheRunsAreDown) {
  Dispatcher& d = dispatcher({"admin-key"});
  v1::Request shutdown;
  shutdown.mutable_shutdown();
  const v1::Reply refused = send(shutdown, 6, "other-key");
  EXPECT_FALSE(refused.ok());
  EXPECT_EQ(refused.error().field(), "shutdown");
  EXPECT_NE(refused.error().reason().find("other-key"), std::string::npos);
  EXPECT_FALSE(d.shutdown_asked());

  shutdown.set_request_id(7);
  d.handle("admin", shutdown, "admin-key");
  EXPECT_TRUE(d.shutdown_asked());
  EXPECT_EQ(clients_.replies.size(), 1u) << "not answered before the runs are down";
  d.request_shutdown_of_runs();
  d.join_runs();
  d.answer_shutdown();
  ASSERT_EQ(clients_.replies.size(), 2u);
  EXPECT_EQ(clients_.replies[1].first, "admin");
  EXPECT_TRUE(clients_.last().ok());
  EXPECT_EQ(clients_.last().request_id(), 7u);
}

TEST_F(DispatcherTest, ARunBeyondTheParticleLimitIsRefusedBeforeAnythingIsMade) {
  options_.max_particles = 200;
  const v1::Reply reply = send(start_request(tiny_scene(), 0.05), 8);
  EXPECT_FALSE(reply.ok());
  EXPECT_EQ(reply.error().field(), "start_run.scene.pile_count");
  EXPECT_EQ(reply.error().reason(), "300 particles, more than max-particles (200) of this server");
  EXPECT_TRUE(std::filesystem::is_empty(options_.run_dir)) << "no run folder, not even a half-made one";
  EXPECT_EQ(send(status(), 9).runs_size(), 0);
}

// With one run at a time: the first StartRun starts, the second is queued;
// a Stop to the queued one ends it without starting; the first runs to its
// run_time through the recorded way out; Status {latest} hands on what the
// clients' side keeps for the run's topics.
TEST_F(DispatcherTest, RunsQueuesAndStopsRunsThroughItsLinksAlone) {
  const v1::Reply first = send(start_request(tiny_scene(), 0.05), 10);
  ASSERT_TRUE(first.ok()) << first.error().reason();
  ASSERT_EQ(first.runs_size(), 1);
  const std::string running = first.runs(0).run_id();
  const v1::Reply second = send(start_request(tiny_scene(), 0.05), 11);
  ASSERT_TRUE(second.ok()) << second.error().reason();
  const std::string queued = second.runs(0).run_id();
  EXPECT_NE(running, queued);
  EXPECT_EQ(second.runs(0).phase(), v1::RUN_PHASE_QUEUED);
  EXPECT_EQ(second.runs(0).queue_position(), 1);

  const v1::Reply stopped = send(stop(queued), 12);
  EXPECT_TRUE(stopped.ok()) << stopped.error().reason();
  EXPECT_EQ(send(status(queued), 13).runs(0).phase(), v1::RUN_PHASE_STOPPED);
  EXPECT_TRUE(std::filesystem::exists(std::filesystem::path(options_.run_dir) / queued / "finished"));

  ASSERT_TRUE(eventually([&] { return links_.saw_status(running, v1::RunStatus::FINISHED); }, 120s));
  EXPECT_EQ(send(status(running), 14).runs(0).phase(), v1::RUN_PHASE_FINISHED);
  const v1::Reply ended = send(stop(running), 15);
  EXPECT_FALSE(ended.ok());
  EXPECT_EQ(ended.error().reason(), running + " has ended");

  clients_.latest = {"bytes-of-a-frame"};
  const v1::Reply latest = send(status(running, true), 16);
  EXPECT_EQ(clients_.asked_prefix.rfind(running, 0), 0u) << clients_.asked_prefix;
  ASSERT_EQ(latest.latest_messages_size(), 1);
  EXPECT_EQ(latest.latest_messages(0), "bytes-of-a-frame");
}

// The transport's refusals of frames it cannot read go through the same
// refusal as the dispatcher's own: the request id echoed, the client's
// bytes escaped.
TEST_F(DispatcherTest, ARefusalEchoesTheRequestIdAndEscapesTheClientsBytes) {
  dispatcher().refuse("client", 42, "request", "a \"run\"\nforged line");
  ASSERT_EQ(clients_.replies.size(), 1u);
  EXPECT_EQ(clients_.last().request_id(), 42u);
  EXPECT_FALSE(clients_.last().ok());
  EXPECT_EQ(clients_.last().error().field(), "request");
  EXPECT_EQ(clients_.last().error().reason().find('\n'), std::string::npos);
}

// A run from a saved state is made off the I/O thread and signalled through
// the links; a fork of a run that does not exist is refused once made.
TEST_F(DispatcherTest, AStartRunFromASavedStateIsMadeOffThreadAndSignalled) {
  v1::Request fork;
  fork.mutable_start_run()->mutable_fork()->set_run_id("run-77");
  fork.set_request_id(17);
  dispatcher().handle("client", fork, "");
  EXPECT_TRUE(clients_.replies.empty()) << "answered once made";
  ASSERT_TRUE(eventually([&] { return links_.made.load() > 0; }, 30s));
  dispatcher().on_made();
  ASSERT_EQ(clients_.replies.size(), 1u);
  EXPECT_FALSE(clients_.last().ok());
  EXPECT_EQ(clients_.last().request_id(), 17u);
  EXPECT_NE(clients_.last().error().reason().find("run-77"), std::string::npos)
      << clients_.last().error().reason();
}

}  // namespace
