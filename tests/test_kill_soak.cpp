// The kill -9 soak (RELIABILITY.md): the real chuted is killed with SIGKILL
// at random moments, CHUTE_SOAK_KILLS times (default 20), while runs take
// tilts, ramps, pauses, checkpoints and holds. A client that retries every
// unanswered request (at least once: every command here is idempotent at its
// step) drives three runs at a time, round after round, until the kills are
// done. Then every run must end bit for bit as the engine alone computes it
// from the same schedule, uninterrupted, and every command the server
// acknowledged must be in the run's event log at the step it was
// acknowledged for.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <map>
#include <memory>
#include <mutex>
#include <random>
#include <thread>

#include "chute/scene.hpp"
#include "chute_eventlog/event_log.hpp"
#include "chute_io/checkpoint.hpp"
#include "chute_scenefile/run_config.hpp"
#include "test_server_util.hpp"
#include "test_util.hpp"

using namespace server_test;

namespace {

int env_int(const char* name, int fallback) {
  const char* v = std::getenv(name);
  return v && *v ? std::atoi(v) : fallback;
}

// One scheduled command: applies after `step`.
struct Scheduled {
  enum Kind { tilt, ramp, pause, checkpoint } kind;
  std::int64_t step;
  double tilt_deg = 0.0, rate = 0.0;
};

struct Acknowledged {
  std::uint64_t request_id;
  std::int64_t effective_step;
  v1::Request::CommandCase what;
};

// The server, killed and restarted by the killer thread; the driver only
// knows its endpoints.
class KilledServer {
 public:
  KilledServer(std::string commands, std::string stream, std::string dir)
      : commands_(std::move(commands)), stream_(std::move(stream)), dir_(std::move(dir)) {
    start();
  }
  // Three runs at once on any machine (the driver holds each in turn).
  void start() {
    server_ = std::make_unique<Chuted>(commands_, stream_, dir_, std::vector<std::string>{"--max-runs", "3"});
  }
  void kill_nine() {
    const int status = server_->kill(SIGKILL);
    EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) << "chuted had exited before the kill";
  }
  Chuted& process() { return *server_; }

 private:
  std::string commands_, stream_, dir_;
  std::unique_ptr<Chuted> server_;
};

// A client that sends each request until it is answered (the server may
// be dead or restarting), keeping its request_id across the tries.
class RetryingClient {
 public:
  RetryingClient(zmq::context_t& ctx, std::string endpoint) : ctx_(ctx), endpoint_(std::move(endpoint)) {}

  v1::Reply call(v1::Request request) {
    request.set_request_id(next_id_++);
    for (int attempt = 0;; ++attempt) {
      if (attempt > 0) ++retried_;
      if (auto reply = try_once(request, 2000ms)) return *reply;
      if (attempt > 600) {
        ADD_FAILURE() << "no reply in 600 tries to " << request.ShortDebugString();
        return {};
      }
    }
  }
  // One try, for a request that must not simply be sent again (StartRun).
  std::optional<v1::Reply> call_once(v1::Request request, std::chrono::milliseconds timeout) {
    request.set_request_id(next_id_++);
    return try_once(request, timeout);
  }
  std::uint64_t last_id() const { return next_id_ - 1; }
  std::int64_t sent() const { return sent_; }
  std::int64_t retried() const { return retried_; }
  // Commands (not Status) answered ok so far; read by the killer thread.
  std::int64_t acknowledged() const { return acknowledged_.load(); }

 private:
  // A socket per try, closed when the try is given up: a request queued for
  // a dead server must not reach its successor later.
  std::optional<v1::Reply> try_once(const v1::Request& request, std::chrono::milliseconds timeout) {
    ++sent_;
    Client client(ctx_, endpoint_);
    client.send(request);
    auto reply = client.receive(timeout);
    if (!reply || reply->request_id() != request.request_id()) return std::nullopt;
    if (reply->ok() && request.command_case() != v1::Request::kStatus) ++acknowledged_;
    return reply;
  }

  zmq::context_t& ctx_;
  std::string endpoint_;
  std::uint64_t next_id_ = 1;
  std::int64_t sent_ = 0, retried_ = 0;
  std::atomic<std::int64_t> acknowledged_{0};
};

struct SoakRun {
  std::string label, id;
  v1::Scene scene;
  double run_time = 0.0;
  std::vector<Scheduled> schedule;
  std::vector<Acknowledged> acknowledged;
};

std::vector<Scheduled> random_schedule(std::mt19937_64& rng, std::int64_t end_step) {
  std::vector<Scheduled> s;
  std::uniform_int_distribution<std::int64_t> gap(200, 1500);
  std::uniform_int_distribution<int> kind(0, 3);
  std::uniform_real_distribution<double> tilt(17.0, 25.0), rate(5.0, 40.0);
  for (std::int64_t step = gap(rng); step < end_step - 200; step += gap(rng)) {
    Scheduled c{static_cast<Scheduled::Kind>(kind(rng)), step};
    if (c.kind == Scheduled::tilt || c.kind == Scheduled::ramp) c.tilt_deg = tilt(rng);
    if (c.kind == Scheduled::ramp) c.rate = rate(rng);
    s.push_back(c);
  }
  return s;
}

// The uninterrupted run, with the engine alone: the tilt of each step from
// the schedule (a ramp moves from the tilt the step before it used, at its
// rate, and stops at its target), pauses, holds and checkpoints change nothing.
chute::Simulation reference_run(const SoakRun& run, std::int64_t end_step) {
  const auto config = chute::scenefile::to_run_config(run.scene);
  chute::Simulation sim = chute::build_scene(config.scene);
  const double dt = config.scene.engine.time_step;
  double from = config.scene.tilt_deg, to = from, rate = 0.0;
  std::int64_t ramp_start = 0;
  bool ramping = false;
  std::size_t next = 0;
  double previous = from;  // the tilt the last step used
  for (std::int64_t step = 0; step < end_step; ++step) {
    for (; next < run.schedule.size() && run.schedule[next].step == step; ++next) {
      const Scheduled& c = run.schedule[next];
      if (c.kind == Scheduled::tilt) {
        from = to = c.tilt_deg;
        ramping = false;
      } else if (c.kind == Scheduled::ramp) {
        from = previous;
        to = c.tilt_deg;
        rate = c.rate;
        ramp_start = step;
        ramping = true;
      }
    }
    double tilt = from;
    if (ramping) {
      const double moved = rate * (static_cast<double>(step + 1 - ramp_start) * dt);
      tilt = moved >= std::abs(to - from) ? to : (to > from ? from + moved : from - moved);
    }
    sim.set_tilt_deg(tilt);
    sim.step();
    previous = tilt;
  }
  return sim;
}

v1::Request for_run(const std::string& id, const Scheduled& c) {
  v1::Request r;
  switch (c.kind) {
    case Scheduled::tilt:
    case Scheduled::ramp:
      r.mutable_set_tilt()->set_run_id(id);
      r.mutable_set_tilt()->set_tilt_deg(c.tilt_deg);
      if (c.kind == Scheduled::ramp) r.mutable_set_tilt()->set_ramp_rate_deg_per_tau(c.rate);
      break;
    case Scheduled::pause:
      r.mutable_pause()->set_run_id(id);
      break;
    case Scheduled::checkpoint:
      r.mutable_checkpoint()->set_run_id(id);
      break;
  }
  r.set_at_step(c.step);
  return r;
}

// Drives the runs of one round from their start to their end, one request
// at a time per run, the runs taking turns.
class Driver {
 public:
  Driver(RetryingClient& client, std::mt19937_64& rng) : client_(client), rng_(rng) {}

  void drive(std::vector<SoakRun>& runs) {
    for (auto& run : runs) start(run);
    std::vector<std::size_t> next(runs.size(), 0);
    std::vector<bool> released(runs.size(), false);
    for (bool busy = true; busy;) {
      busy = false;
      for (std::size_t i = 0; i < runs.size(); ++i) {
        SoakRun& run = runs[i];
        if (released[i]) continue;
        busy = true;
        if (next[i] == run.schedule.size()) {
          hold(run, std::nullopt);  // on to the end of its run_time
          released[i] = true;
          continue;
        }
        const Scheduled& c = run.schedule[next[i]++];
        command(run, for_run(run.id, c), c.step);
        hold(run, c.step);
        wait_held(run, c.step);
        if (c.kind == Scheduled::pause) {
          // Paused (and held) for a while, so that kills find it paused.
          std::this_thread::sleep_for(
              std::chrono::milliseconds(std::uniform_int_distribution<int>(0, 300)(rng_)));
          v1::Request resume;
          resume.mutable_resume()->set_run_id(run.id);
          resume.set_at_step(c.step);
          command(run, resume, c.step);
        }
      }
    }
    for (auto& run : runs)
      ASSERT_TRUE(eventually([&] { return status(run).phase() == v1::RUN_PHASE_FINISHED; }, 300000ms))
          << run.id << " did not finish: " << status(run).ShortDebugString();
  }

 private:
  // StartRun is not idempotent: a try without a reply may still have made
  // the run (logged, then the server killed; or delivered to the restarted
  // server before the try was given up). So each try is sent once, and
  // before the next the run is looked for by its label, after a pause that
  // lets a request the closed socket had delivered be taken first.
  void start(SoakRun& run) {
    v1::Request r;
    *r.mutable_start_run()->mutable_scene() = run.scene;
    r.mutable_start_run()->set_run_time(run.run_time);
    r.mutable_start_run()->set_hold_at_start(true);
    r.mutable_start_run()->set_label(run.label);
    for (;;) {
      v1::Request list;
      list.mutable_status();
      const v1::Reply listed = client_.call(list);
      for (const auto& info : listed.runs())
        if (info.label() == run.label) run.id = info.run_id();
      if (!run.id.empty()) return;
      const std::optional<v1::Reply> started = client_.call_once(r, 5000ms);
      if (!started) {
        std::this_thread::sleep_for(500ms);
        continue;
      }
      if (started->ok()) {
        run.id = started->runs(0).run_id();
        run.acknowledged.push_back({client_.last_id(), 0, v1::Request::kStartRun});
        return;
      }
      ADD_FAILURE() << "StartRun refused: " << started->error().reason();
      return;
    }
  }

  void command(SoakRun& run, const v1::Request& r, std::int64_t expected_step) {
    const v1::Reply reply = client_.call(r);
    ASSERT_TRUE(reply.ok()) << run.id << ": " << r.ShortDebugString()
                            << " refused: " << reply.error().reason();
    EXPECT_EQ(reply.effective_step(), expected_step) << r.ShortDebugString();
    run.acknowledged.push_back({client_.last_id(), reply.effective_step(), r.command_case()});
  }

  void hold(SoakRun& run, std::optional<std::int64_t> step) {
    v1::Request r;
    r.mutable_hold()->set_run_id(run.id);
    if (step) r.mutable_hold()->set_step(*step);
    const v1::Reply reply = client_.call(r);
    ASSERT_TRUE(reply.ok()) << run.id << ": " << r.ShortDebugString()
                            << " refused: " << reply.error().reason();
    run.acknowledged.push_back({client_.last_id(), reply.effective_step(), v1::Request::kHold});
  }

  v1::RunInfo status(const SoakRun& run) {
    v1::Request r;
    r.mutable_status()->set_run_id(run.id);
    const v1::Reply reply = client_.call(r);
    return reply.runs_size() == 1 ? reply.runs(0) : v1::RunInfo{};
  }

  void wait_held(const SoakRun& run, std::int64_t step) {
    ASSERT_TRUE(eventually(
        [&] {
          const v1::RunInfo info = status(run);
          // Three runs may run at once: a queued one is a run made twice.
          if (info.phase() == v1::RUN_PHASE_QUEUED) {
            ADD_FAILURE() << run.id << " is queued: a StartRun made two runs";
            return true;
          }
          return info.held() && info.step() == step;
        },
        300000ms))
        << run.id << " never held at step " << step << ": " << status(run).ShortDebugString();
  }

  RetryingClient& client_;
  std::mt19937_64& rng_;
};

}  // namespace

TEST(KillSoak, RandomKillNinesDuringRunsLoseNoCommandAndChangeNoBit) {
  const int kills_wanted = env_int("CHUTE_SOAK_KILLS", 20);
  std::mt19937_64 rng(static_cast<std::uint64_t>(env_int("CHUTE_SOAK_SEED", 1)));
  zmq::context_t ctx;
  const auto dir = temp_dir("chuted-soak");
  const auto [commands, stream] = free_endpoints();
  KilledServer server(commands, stream, dir.string());

  // The killer: while a round is on, kills the server with SIGKILL and
  // starts it again on the same run directory. Two kills in three come
  // after a random 0.1 to 1.5 s; the third comes the moment the client has
  // an acknowledgement, when the command has only just been logged.
  RetryingClient client(ctx, commands);
  std::atomic<bool> round_on{false}, done{false};
  std::atomic<int> kills{0}, kills_at_acknowledgement{0};
  std::mt19937_64 killer_rng(rng());
  std::thread killer([&] {
    while (kills.load() < kills_wanted && !done.load()) {
      if (!round_on.load()) {
        std::this_thread::sleep_for(10ms);
        continue;
      }
      const bool at_acknowledgement = std::uniform_int_distribution<int>(0, 2)(killer_rng) == 0;
      if (at_acknowledgement) {
        const std::int64_t seen = client.acknowledged();
        while (client.acknowledged() == seen && round_on.load()) std::this_thread::sleep_for(100us);
      } else {
        std::this_thread::sleep_for(
            std::chrono::milliseconds(std::uniform_int_distribution<int>(100, 1500)(killer_rng)));
      }
      if (!round_on.load()) continue;
      server.kill_nine();
      ++kills;
      if (at_acknowledgement) ++kills_at_acknowledgement;
      server.start();
    }
  });

  Driver driver(client, rng);
  std::vector<SoakRun> all;
  std::uint64_t seed = 11;
  for (int round = 0; kills.load() < kills_wanted; ++round) {
    std::vector<SoakRun> runs(3);
    for (std::size_t i = 0; i < runs.size(); ++i) {
      SoakRun& run = runs[i];
      run.label = "soak-" + std::to_string(round) + "-" + std::to_string(i);
      run.scene = tiny_scene();
      run.scene.set_seed(seed++);
      run.scene.set_checkpoint_interval(std::uniform_int_distribution<int>(300, 1500)(rng));
      run.run_time = 1.0;  // 10000 steps
      run.schedule = random_schedule(rng, 10000);
    }
    round_on = true;
    driver.drive(runs);
    round_on = false;
    if (HasFatalFailure()) break;
    all.insert(all.end(), runs.begin(), runs.end());
  }
  done = true;
  killer.join();
  ASSERT_FALSE(HasFatalFailure());
  EXPECT_EQ(kills.load(), kills_wanted);

  // Each run once, none lost, each finished bit for bit as uninterrupted,
  // and each acknowledged command logged at its step.
  v1::Request list;
  list.mutable_status();
  EXPECT_EQ(client.call(list).runs_size(), static_cast<int>(all.size()));
  std::int64_t acknowledged = 0, scheduled = 0, lost = 0, changed = 0;
  for (const SoakRun& run : all) {
    const auto config = chute::scenefile::to_run_config(run.scene);
    const std::int64_t end = std::llround(run.run_time / config.scene.engine.time_step);
    const auto final_state = chute_io::read_checkpoint((dir / run.id / "final.h5").string());
    EXPECT_EQ(final_state.state.step, end) << run.id;
    const chute::Simulation reference = reference_run(run, end);
    EXPECT_TRUE(chute::testing::same_bits(final_state.state.tilt_deg, reference.tilt_deg())) << run.id;
    const std::string difference =
        chute::testing::difference_by_id(final_state.state.particles, reference.particles());
    if (!difference.empty()) ++changed;
    EXPECT_EQ(difference, "") << run.id << " differs from the uninterrupted run";

    const auto log = chute::eventlog::read_event_log((dir / run.id / "events.log").string());
    EXPECT_FALSE(log.tail_damaged) << run.id << ": " << log.tail_reason;
    std::multimap<std::uint64_t, std::int64_t> logged;
    for (const auto& record : log.records) logged.emplace(record.command().request_id(), record.step());
    for (const Acknowledged& a : run.acknowledged) {
      const auto [first, last] = logged.equal_range(a.request_id);
      bool found = false;
      for (auto it = first; it != last; ++it)
        found = found || a.what == v1::Request::kStartRun || it->second == a.effective_step;
      if (!found) ++lost;
      EXPECT_TRUE(found) << run.id << ": acknowledged request " << a.request_id << " (command case " << a.what
                         << ", step " << a.effective_step << ") is not in the event log";
    }
    acknowledged += static_cast<std::int64_t>(run.acknowledged.size());
    scheduled += static_cast<std::int64_t>(run.schedule.size());
  }
  v1::Request shutdown;
  shutdown.mutable_shutdown();
  EXPECT_TRUE(client.call(shutdown).ok());
  const int exit_status = server.process().wait();
  EXPECT_TRUE(WIFEXITED(exit_status) && WEXITSTATUS(exit_status) == 0);

  std::printf(
      "kill soak: %d kills (%d the moment a command was acknowledged), %zu runs, %lld scheduled commands, "
      "%lld acknowledged requests, "
      "%lld requests sent (%lld sent again after no reply), %lld acknowledged and lost, "
      "%lld runs that differ from the engine's\n",
      kills.load(), kills_at_acknowledgement.load(), all.size(), static_cast<long long>(scheduled),
      static_cast<long long>(acknowledged), static_cast<long long>(client.sent()),
      static_cast<long long>(client.retried()), static_cast<long long>(lost),
      static_cast<long long>(changed));
  RecordProperty("kills", kills.load());
  RecordProperty("runs", static_cast<int>(all.size()));
  if (!HasFailure()) std::filesystem::remove_all(dir);
}
