#include "chute_client/start.hpp"

#include "chute/v1/run.pb.h"

namespace chute::client {

v1::Reply start_run(CommandClient& commands, StartOptions options) {
  if (!options.from_run.empty() && !options.from_step) {
    // A run that ended before the server's last restart is not listed: it
    // forks from its latest saved state, as an ended one does.
    const v1::Reply status = commands.call(status_request(options.from_run));
    const v1::RunPhase phase =
        status.ok() && status.runs_size() > 0 ? status.runs(0).phase() : v1::RUN_PHASE_UNSPECIFIED;
    if (phase == v1::RUN_PHASE_RUNNING || phase == v1::RUN_PHASE_PAUSED) {
      const v1::Reply checkpoint = commands.call_ok(checkpoint_request(options.from_run));
      options.from_step = checkpoint.effective_step();
    }
  }
  return commands.call_ok(start_request(options));
}

}  // namespace chute::client
