#pragma once
// Runs a parsed protocol against the server as a schedule on the run's own
// clock, so that the same protocol gives the same run bit for bit on any
// machine and any number of threads.
//
// The run starts held at its first step (StartRun.hold_at_start) and is
// never let past the protocol's clock: `run T tau` moves the hold T tau on
// and waits until the run is held there; every command carries the step of
// the clock (Request.at_step) and so applies exactly there; `wait steady`
// and `wait rest` hold the run at the first classification that finds the
// state (Hold.until_flow_state) and continue the clock from that step. A
// recording starts before the run moves past the step at which `record`
// stands. When the protocol ends the hold is released and the run goes on
// as it would without a protocol. Progress goes to stderr every few seconds
// unless --quiet.
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "chute_client/protocol.hpp"
#include "chute_client/session.hpp"

namespace chute::client {

// Where a protocol stands: enough to continue it after the client was
// stopped (a campaign keeps it in its state file).
struct ProtocolProgress {
  std::string run_id;         // empty until the start step has a reply
  std::size_t next_step = 0;  // index of the next step to carry out
  long long clock = 0;        // the step the next command applies at
  double time_step = 1e-4;    // the run's dt [tau]
};

struct ProtocolOptions {
  // Called after every step that moved the progress.
  std::function<void(const ProtocolProgress&)> on_progress;
  // Seconds to keep retrying a server that does not answer (it may be
  // restarting) before giving up; 0: give up at the first timeout.
  double patience_s = 0;
  std::string label;          // StartRun.label; with patience, a lost StartRun reply is found by it
  bool wait_for_end = false;  // after the last step, wait until the run has ended
};

// Runs steps[progress.next_step...]: all of them for a new progress, the
// rest of them for one saved earlier (a recording the steps before it
// started is continued). An exit code; throws ClientError.
int run_protocol(const Session& session, const std::vector<ProtocolStep>& steps,
                 ProtocolProgress progress = {}, const ProtocolOptions& options = {});

}  // namespace chute::client
