#include "chuted/stream_cache.hpp"

#include <random>

namespace chute::server {

void StreamCache::remember(const std::string& topic, zmq::message_t& message) {
  latest_[topic].copy(message);
}

std::vector<std::pair<std::string, std::string>> StreamCache::latest_matching(
    const std::string& prefix) const {
  std::vector<std::pair<std::string, std::string>> out;
  for (const auto& [topic, message] : latest_)
    if (topic.compare(0, prefix.size(), prefix) == 0) out.emplace_back(topic, message.to_string());
  return out;
}

std::uint64_t new_server_instance() {
  std::random_device random;
  return (static_cast<std::uint64_t>(random()) << 32) ^ random();
}

}  // namespace chute::server
