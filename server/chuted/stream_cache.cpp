#include "chuted/stream_cache.hpp"

#include <random>

namespace chute::server {

std::string stream_topic(const std::string& run_id, const std::string& kind) { return run_id + "/" + kind; }

std::string stream_kind(const v1::StreamMessage& message) {
  switch (message.body_case()) {
    case v1::StreamMessage::kProfile:
      return "profile";
    case v1::StreamMessage::kTrace:
      return "trace";
    case v1::StreamMessage::kStatus:
      return "status";
    case v1::StreamMessage::kAppliedCommand:
      return "command";
    default:
      return "unknown";
  }
}

StreamCache::StreamCache() {
  std::random_device random;
  instance_ = (static_cast<std::uint64_t>(random()) << 32) ^ random();
}

std::pair<std::string, std::string> StreamCache::publish(v1::StreamMessage message) {
  const std::string topic = stream_topic(message.header().run_id(), stream_kind(message));
  message.mutable_header()->set_sequence(++sequence_[topic]);
  message.mutable_header()->set_server_instance(instance_);
  std::string bytes = message.SerializeAsString();
  latest_[topic] = bytes;
  return {topic, std::move(bytes)};
}

std::vector<std::pair<std::string, std::string>> StreamCache::latest_matching(
    const std::string& prefix) const {
  std::vector<std::pair<std::string, std::string>> out;
  for (const auto& [topic, bytes] : latest_)
    if (topic.compare(0, prefix.size(), prefix) == 0 && topic.size() >= prefix.size())
      out.emplace_back(topic, bytes);
  return out;
}

}  // namespace chute::server
