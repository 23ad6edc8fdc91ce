#pragma once
// The stream's names, shared by the server that publishes and the clients
// that subscribe (stream.proto): the kind of a message, its topic, and the
// welcome every new connection gets.
#include <string>
#include <string_view>

#include "chute/v1/stream.pb.h"

namespace chute::proto {

// The one-frame message the server's stream socket sends to every new connection.
inline constexpr const char* kStreamWelcome = "!welcome";

// "profile", "trace", "status" or "command"; "" for a message without a body.
inline std::string stream_kind(const v1::StreamMessage& message) {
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
      return "";
  }
}

// "<run_id>/<kind>"; with kind "": the prefix of every topic of the run.
inline std::string stream_topic(const std::string& run_id, std::string_view kind) {
  return run_id + "/" + std::string(kind);
}

}  // namespace chute::proto
