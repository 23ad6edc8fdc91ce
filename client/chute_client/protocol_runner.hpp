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
#include <vector>

#include "chute_client/protocol.hpp"
#include "chute_client/session.hpp"

namespace chute::client {

// An exit code; throws ClientError.
int run_protocol(const Session& session, const std::vector<ProtocolStep>& steps);

}  // namespace chute::client
