#pragma once
// The stream's bookkeeping, owned by the I/O thread: sequence numbers per
// run and kind (from 1), and the latest message of each topic, which
// Status {latest} hands to a subscriber that joins late (stream.proto).
#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "chute/v1/stream.pb.h"

namespace chute::server {

// The one-frame message the stream socket sends to every new connection.
inline constexpr const char* kStreamWelcome = "!welcome";

// "<run_id>/<kind>", kind one of profile, trace, status, command.
std::string stream_topic(const std::string& run_id, const std::string& kind);
std::string stream_kind(const v1::StreamMessage& message);

class StreamCache {
 public:
  StreamCache();
  // Numbers the message (header.sequence), remembers it as its topic's
  // latest, and returns the topic and the bytes to send.
  std::pair<std::string, std::string> publish(v1::StreamMessage message);
  // The latest message of every topic starting with `prefix`, in topic order.
  std::vector<std::pair<std::string, std::string>> latest_matching(const std::string& prefix) const;

 private:
  std::uint64_t instance_;  // StreamHeader.server_instance: random per process
  std::map<std::string, std::uint64_t> sequence_;
  std::map<std::string, std::string> latest_;
};

}  // namespace chute::server
