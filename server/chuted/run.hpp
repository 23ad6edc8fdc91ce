#pragma once
// One run as the I/O thread sees it: its thread, which runs run_loop()
// (run_loop.hpp) with the way out its RunLinks make (links.hpp), the queue
// it submits commands to, and what Status reports.
#include <atomic>
#include <cstdint>
#include <optional>
#include <string>
#include <thread>

#include "chuted/links.hpp"
#include "chuted/run_state.hpp"

namespace chute::server {

class Run {
 public:
  // `links` make the run's way out, in its thread; they outlive the run.
  Run(RunSetup setup, RunLinks& links);
  ~Run();
  Run(const Run&) = delete;
  Run& operator=(const Run&) = delete;

  // Starts the run's thread. Until then the run is queued: commands wait in
  // its queue, and stop_queued() ends it without ever starting it.
  void start();
  bool started() const { return thread_.joinable() || exited_.load(); }
  void set_queue_position(std::int64_t position);  // 0: not queued
  std::int64_t queue_position() const { return shared_.queue_position.load(); }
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
  // The step `request` was logged at, if this very request is in the run's
  // log (a copy sent again is answered with it, even once the run ended).
  std::optional<std::int64_t> logged_step(const v1::Request& request) const {
    return setup_.logged.logged_step(request);
  }
  void join();

  const std::string& id() const { return setup_.id; }
  std::int64_t pile_count() const { return setup_.config.scene.pile_count; }
  // The MPI processes it runs on (1: in chuted's own process); the slots of max-runs it takes.
  std::int64_t processes() const { return setup_.config.processes; }
  const RunNeeds& needs() const { return setup_.needs; }
  v1::RunInfo info() const;

 private:
  void main();

  RunSetup setup_;
  RunLinks& links_;
  std::thread thread_;
  std::atomic<bool> exited_{false};
  RunShared shared_;
};

}  // namespace chute::server
