#pragma once
// The stream channel: a SUB socket subscribed to "<run_id>/". It joins late
// as stream.proto describes (the welcome, then the latest messages from a
// Status reply, then the live stream without what the latest already
// covered) and keeps, per kind, the sequence numbers that never arrived.
#include <chrono>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>
#include <zmq.hpp>

#include "chute/v1/stream.pb.h"
#include "chute_client/curve_keys.hpp"
#include "chute_proto/stream_topics.hpp"

namespace chute::client {

// Body kinds as they appear in topics.
inline constexpr const char* kKinds[] = {"profile", "trace", "status", "command"};

struct Gap {
  std::uint64_t first = 0, last = 0;  // missing sequence numbers, inclusive
};

// Sequence bookkeeping per kind. Gaps are counted between messages that
// arrived, never before the first (a subscriber that joins late has not
// "lost" what came before it). A restarted server (another instance)
// numbers from 1 again, and integrates its runs again from their last
// checkpoint: what it sends for steps already received is the same again
// and is dropped (a trace or profile at the last step received, a command
// or status before it).
class GapTracker {
 public:
  // False for a duplicate (or older, or replayed) message, which the caller
  // drops. A message after a gap returns true and sets *gap.
  bool accept(const std::string& kind, std::uint64_t sequence, std::optional<Gap>* gap = nullptr,
              std::uint64_t instance = 0, std::int64_t step = 0);
  // Continues from a recording's last message of `kind`.
  void resume(const std::string& kind, std::uint64_t last_sequence, std::uint64_t instance,
              std::int64_t last_step);
  const std::map<std::string, std::vector<Gap>>& gaps() const { return gaps_; }

 private:
  std::map<std::string, std::uint64_t> last_, instance_;  // instance_: the server that numbered the last one
  std::map<std::string, std::int64_t> last_step_, replayed_until_;
  std::map<std::string, std::vector<Gap>> gaps_;
};

struct Received {
  std::string kind;
  v1::StreamMessage message;
  std::optional<Gap> gap;  // set when messages of this kind were missed just before this one
};

using proto::kStreamWelcome;

class StreamClient {
 public:
  StreamClient(zmq::context_t& context, const std::string& endpoint, const std::string& run_id,
               const CurveClientKeys& curve = {});
  GapTracker& tracker() { return tracker_; }
  // Waits up to `wait` for the server's welcome: once it has come, the
  // subscription is on its way, and Status {latest} may be asked. False if
  // it did not come (live messages that came meanwhile are kept).
  bool wait_welcome(std::chrono::milliseconds wait);
  // The latest messages of a Status {latest} reply: next() returns them
  // first, and the live stream goes on after them.
  void take_latest(const v1::Reply& status);
  // The next new message of the run, or nothing after `wait`.
  std::optional<Received> next(std::chrono::milliseconds wait);
  const GapTracker& tracker() const { return tracker_; }

 private:
  // The next message of the run off the socket (the welcome noted, foreign
  // topics skipped), not yet checked against the tracker.
  std::optional<Received> receive(std::chrono::milliseconds wait);
  std::optional<Received> accepted(Received received);

  zmq::socket_t socket_;
  std::string prefix_;
  GapTracker tracker_;
  bool welcomed_ = false;
  std::vector<Received> pending_;  // the latest, then live messages read while waiting for the welcome
};

}  // namespace chute::client
