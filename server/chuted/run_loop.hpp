#pragma once
// A run from its preparation to its end, in the run's own thread, knowing
// no transport: it prepares or restores the simulation, replays the event
// log, then between steps takes the queued commands in order (each is
// converted once to the RunCommand it applies, appended to the event log,
// synced, applied, then acknowledged), applies the scheduled ones at their
// steps, has RunMeasurements measure, checkpoints, and sends its stream
// messages and replies to a RunOutput.
#include <cstdint>
#include <string>

#include "chute/v1/commands.pb.h"
#include "chute/v1/event_log.pb.h"
#include "chute/v1/stream.pb.h"
#include "chuted/run_command.hpp"
#include "chuted/run_state.hpp"

namespace chute::server {

// Where a run's messages go (RunPublisher: to the I/O thread).
class RunOutput {
 public:
  virtual ~RunOutput() = default;
  virtual void stream(v1::StreamMessage& message) = 0;
  // To the client `identity` ("": nobody asked).
  virtual void reply(const std::string& identity, const v1::Reply& reply) = 0;
};

// Returns when the run has ended (finished, stopped, failed: marked on
// disk) or was asked to shut down (checkpointed, left to resume).
void run_loop(RunSetup& setup, RunShared& shared, RunOutput& output);

// A command to a run that is not integrating yet (queued, or being
// prepared): logged now, at its at_step or the run's first step, and
// acknowledged; the run applies it from the log when it starts.
v1::Reply log_while_queued(RunSetup& setup, RunShared& shared, const v1::Request& request);
// The same, with the request already converted to `command` (command_of).
v1::Reply log_command_while_queued(RunSetup& setup, RunShared& shared, const v1::Request& request,
                                   const RunCommand& command);

// The event-log record of `request` applied after `step`, stamped now.
v1::EventRecord record_of(const v1::Request& request, std::int64_t step);

}  // namespace chute::server
