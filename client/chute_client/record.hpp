#pragma once
// `record`: subscribes to a run, stores its Scene and writes every new
// message to HDF5 until the run ends, the --until condition holds, the
// --duration has passed, Ctrl-C, or *stop (for the protocol's background
// recorder). Gaps are reported on stderr at the end.
#include <atomic>
#include <optional>
#include <string>

#include "chute_client/session.hpp"

namespace chute::client {

struct RecordOptions {
  std::string run_id;
  std::string path;
  std::string until = "finished";  // finished, steady, rest
  std::optional<double> duration;  // [tau] of simulated time from the start of recording
  const std::atomic<bool>* stop = nullptr;
  // Set once the first message of the run has arrived: the subscription is
  // live and nothing after it is lost (for the protocol's recorder).
  std::atomic<bool>* ready = nullptr;
  // Continue the recording at `path` (made by an earlier record of this
  // run): messages after its last ones are appended, a gap between is noted.
  bool append = false;
};

// Returns an exit code (kRunFailed when the run failed); throws ClientError.
int record_run(const Session& session, const RecordOptions& options);

}  // namespace chute::client
