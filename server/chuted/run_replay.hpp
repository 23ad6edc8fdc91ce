#pragma once
// How a run that starts (again) takes its event log: the order in which
// the logged commands apply, which of them the restored state already
// holds, and which waits for a flow state the log says was reached.
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "chute/v1/event_log.pb.h"
#include "chute_eventlog/event_log.hpp"
#include "chuted/run_state.hpp"

namespace chute::server {

struct ReplayedRecord {
  v1::EventRecord record;
  // A Hold waiting for a flow state that a later server-made Hold in the log
  // resolved: the run replays that Hold instead of classifying anew (the
  // flow-state window starts empty after a restart, so it could decide
  // otherwise).
  bool wait_resolved = false;
};

struct ReplayPlan {
  // Already in the restored state: they only set the control state, in this order.
  std::vector<ReplayedRecord> in_state;
  // Applied (again) at their steps, in this order.
  std::vector<ReplayedRecord> to_apply;
};

// `logged`: the run's event log (its StartRun is skipped);
// `logged_while_queued`: records appended after it was read, while the run
// waited to start (none of them is in any saved state); `restored_step`:
// the step of the checkpoint the run resumes from (none: it starts from
// its first state, so every record applies at its step). Records apply by
// step, and in log order within a step (a scheduled command is logged
// before its step comes).
ReplayPlan plan_replay(const std::vector<v1::EventRecord>& logged,
                       const std::vector<v1::EventRecord>& logged_while_queued,
                       std::optional<std::int64_t> restored_step);

// RunSetup::now_floor from a run's recovered log: the latest step of a
// command sent for "now" (neither at_step nor at_time), StartRun aside.
std::int64_t now_floor_of(const std::vector<v1::EventRecord>& records);

// A run taken up again from its folder, by a restarted server or after its
// MPI job was lost: `log` (its event log, opened) becomes the setup's, with
// what the log holds, the "now" floor it sets, and the checkpoint the run
// goes on from (none: from its origin or seed).
void resume_from_log(RunSetup& setup, std::unique_ptr<eventlog::EventLogWriter> log);

}  // namespace chute::server
