#pragma once
// The latest message of each topic, owned by the I/O thread, which
// Status {latest} hands to a subscriber that joins late (stream.proto).
// The messages arrive numbered and serialised (run_publisher.hpp): kept as
// ZeroMQ messages, they are shared with the stream socket, not copied.
#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>
#include <zmq.hpp>

#include "chute_proto/stream_topics.hpp"

namespace chute::server {

using proto::kStreamWelcome;
using proto::stream_topic;

class StreamCache {
 public:
  // Keeps `message` as its topic's latest (sharing its bytes).
  void remember(const std::string& topic, zmq::message_t& message);
  // The latest message of every topic starting with `prefix`, in topic order.
  std::vector<std::pair<std::string, std::string>> latest_matching(const std::string& prefix) const;

 private:
  std::map<std::string, zmq::message_t> latest_;
};

// StreamHeader.server_instance: random per server process.
std::uint64_t new_server_instance();

}  // namespace chute::server
