#pragma once
// One run: its own thread with its own chute::Simulation, a queue of
// commands, and a RunPublisher (run_publisher.hpp) to the I/O thread,
// which forwards its stream messages and replies.
//
// Between steps the run takes its queued commands in order; each is
// appended to the event log (synced), applied, then acknowledged.
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>
#include <zmq.hpp>
#include <zmq_addon.hpp>

#include "chute/v1/commands.pb.h"
#include "chute/v1/event_log.pb.h"
#include "chute/v1/run.pb.h"
#include "chute_eventlog/event_log.hpp"
#include "chute_scenefile/run_config.hpp"
#include "chuted/admission.hpp"
#include "chuted/run_dir.hpp"

namespace chute::server {

struct RunSetup {
  std::string id;
  RunPaths paths;
  scenefile::RunConfig config;
  v1::Scene scene;                                   // complete (scenefile::to_proto of config)
  std::optional<double> run_time;                    // [tau]
  std::unique_ptr<eventlog::EventLogWriter> log;     // StartRun already appended
  std::vector<v1::EventRecord> logged_while_queued;  // appended to `log` after it was opened
  bool resume = false;                               // continue from checkpoint + log
  bool hold_at_start = false;                        // StartRun.hold_at_start
  std::string label;                                 // StartRun.label
  // A run from a saved state starts from paths.origin (written when the run
  // was accepted), at this step; a fresh pour starts at step 0.
  v1::RunOrigin origin;
  // A resumed run goes on from its checkpoint's step (-1: none, from its origin).
  std::int64_t checkpoint_step = -1;
  std::int64_t first_step() const { return checkpoint_step >= 0 ? checkpoint_step : origin.step(); }
  int omp_threads = 1;
  RunNeeds needs;  // estimated when admitted
};

struct QueuedCommand {
  std::string identity;  // the client's ROUTER identity ("" for none)
  v1::Request request;
};

class Run {
 public:
  // `server_instance` numbers the run's stream messages (StreamHeader).
  Run(RunSetup setup, zmq::context_t& context, std::string inproc_endpoint, std::uint64_t server_instance);
  ~Run();
  Run(const Run&) = delete;
  Run& operator=(const Run&) = delete;

  // Starts the run's thread. Until then the run is queued: commands wait in
  // its queue, and stop_queued() ends it without ever starting it.
  void start();
  bool started() const { return thread_.joinable() || exited_.load(); }
  void set_queue_position(std::int64_t position);  // 0: not queued
  std::int64_t queue_position() const { return queue_position_.load(); }
  // A run that ended before this server started, as its `finished` marker
  // says (it is listed, answers Status, and can be forked; nothing starts).
  void mark_ended(const EndedMarker& marker);
  // Logs the Stop and marks the run stopped; for a run that never started.
  void stop_queued(const v1::Request& stop);
  // A command to a run that has not started: logged now (at its at_step, or
  // at the run's first step) and acknowledged; the run applies it from the
  // log when it starts. Called on the I/O thread, before start().
  v1::Reply log_while_queued(const v1::Request& request);
  void submit(QueuedCommand command);
  // Checkpoint and leave the run unfinished (a restart resumes it).
  void request_shutdown();
  bool exited() const { return exited_.load(); }
  bool ended() const;  // finished, stopped or failed
  void join();

  const std::string& id() const { return setup_.id; }
  std::int64_t pile_count() const { return setup_.config.scene.pile_count; }
  const RunNeeds& needs() const { return setup_.needs; }
  v1::RunInfo info() const;

 private:
  void main();

  RunSetup setup_;
  zmq::context_t& context_;
  std::string inproc_;
  std::uint64_t server_instance_;
  std::thread thread_;

  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<QueuedCommand> queue_;
  std::atomic<bool> shutdown_{false}, exited_{false};

  // What Status reports, written by the run thread.
  std::atomic<int> phase_{v1::RUN_PHASE_PREPARING};
  std::atomic<int> flow_state_{v1::FLOW_STATE_UNSPECIFIED};
  std::atomic<std::int64_t> step_{0};
  std::atomic<double> tilt_{0.0};
  std::atomic<std::int64_t> hold_step_{-1};
  std::atomic<int> hold_until_{v1::FLOW_STATE_UNSPECIFIED};
  std::atomic<int> hold_reached_{v1::FLOW_STATE_UNSPECIFIED};
  std::atomic<std::int64_t> queue_position_{0};
  std::string failure_;  // under mutex_
  std::string warning_;  // under mutex_: the standing I/O warning, "" if none

  friend class RunThread;  // run.cpp: the thread's own state (simulation, measurements, socket)
};

}  // namespace chute::server
