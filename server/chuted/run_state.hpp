#pragma once
// What a run's thread and the I/O thread share: the run's setup, its queue
// of commands, and what Status reports of it (written by the run's thread).
#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "chute/v1/commands.pb.h"
#include "chute/v1/event_log.pb.h"
#include "chute/v1/run.pb.h"
#include "chute_eventlog/event_log.hpp"
#include "chute_scenefile/run_config.hpp"
#include "chuted/admission.hpp"
#include "chuted/logged_requests.hpp"
#include "chuted/rank_launcher.hpp"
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
  LoggedRequests logged;                             // every request in `log`: a copy is not logged again
  bool resume = false;                               // continue from checkpoint + log
  bool hold_at_start = false;                        // StartRun.hold_at_start
  std::string label;                                 // StartRun.label
  // A run from a saved state starts from paths.origin (written when the run
  // was accepted), at this step; a fresh pour starts at step 0.
  v1::RunOrigin origin;
  // A resumed run goes on from its checkpoint's step (-1: none, from its origin).
  std::int64_t checkpoint_step = -1;
  std::int64_t first_step() const { return checkpoint_step >= 0 ? checkpoint_step : origin.step(); }
  // A resumed run had reached at least this step before the restart: the
  // latest step at which its log holds a command sent for "now" (no step,
  // no time; -1: none). A command for "now" is logged no earlier, so that it
  // comes after everything the run had taken before (a Hold sent while the
  // resumed run replays from an older checkpoint would otherwise be undone
  // by an earlier one replayed after it).
  std::int64_t now_floor = -1;
  std::int64_t now(std::int64_t step) const { return std::max(step, now_floor); }
  int omp_threads = 1;
  RankLauncher launcher;  // for a run on MPI processes (config.processes > 1)
  RunNeeds needs;         // estimated when admitted
};

struct QueuedCommand {
  std::string identity;  // the client's ROUTER identity ("" for none)
  v1::Request request;
};

// The queue (under `mutex`) and the reported state. The run's thread takes
// the queue between steps and writes the rest; the I/O thread submits
// commands and reads the state for Status.
struct RunShared {
  mutable std::mutex mutex;
  std::condition_variable wake;
  std::deque<QueuedCommand> queue;
  std::atomic<bool> shutdown{false};

  std::atomic<int> phase{v1::RUN_PHASE_PREPARING};
  std::atomic<int> flow_state{v1::FLOW_STATE_UNSPECIFIED};
  // The windows the flow state was judged over [tau] (FlowStateWindow).
  std::atomic<double> flow_window_tau{0.0};
  std::atomic<double> flow_trend_window_tau{0.0};
  std::atomic<std::int64_t> step{0};
  // The tilt the run's next step integrates with (RunControl owns the tilt;
  // this is its reported copy).
  std::atomic<double> tilt{0.0};
  std::atomic<std::int64_t> hold_step{-1};
  std::atomic<int> hold_until{v1::FLOW_STATE_UNSPECIFIED};
  std::atomic<int> hold_reached{v1::FLOW_STATE_UNSPECIFIED};
  std::atomic<std::int64_t> queue_position{0};
  std::string failure;  // under mutex
  std::string warning;  // under mutex: the standing I/O warning, "" if none
};

}  // namespace chute::server
