#include "chute_client/stream.hpp"

#include <iterator>
#include <zmq_addon.hpp>  // recv_multipart

#include "chute_client/errors.hpp"

namespace chute::client {

bool GapTracker::accept(const std::string& kind, std::uint64_t sequence, std::optional<Gap>* gap) {
  if (gap) gap->reset();
  auto it = last_.find(kind);
  if (it == last_.end()) {
    last_[kind] = sequence;
    return true;
  }
  if (sequence <= it->second) return false;
  if (sequence > it->second + 1) {
    const Gap g{it->second + 1, sequence - 1};
    gaps_[kind].push_back(g);
    if (gap) *gap = g;
  }
  it->second = sequence;
  return true;
}

StreamClient::StreamClient(zmq::context_t& context, const std::string& endpoint, const std::string& run_id)
    : socket_(context, zmq::socket_type::sub), prefix_(run_id + "/") {
  socket_.set(zmq::sockopt::linger, 0);
  socket_.set(zmq::sockopt::subscribe, prefix_);
  try {
    socket_.connect(endpoint);
  } catch (const zmq::error_t& e) {
    throw ClientError(kUsage, "bad stream endpoint " + endpoint + ": " + e.what());
  }
}

std::optional<Received> StreamClient::next(std::chrono::milliseconds wait) {
  const auto deadline = std::chrono::steady_clock::now() + wait;
  for (;;) {
    auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    if (left.count() < 0) left = std::chrono::milliseconds(0);
    zmq::pollitem_t item{socket_.handle(), 0, ZMQ_POLLIN, 0};
    if (zmq::poll(&item, 1, left) == 0) return std::nullopt;
    std::vector<zmq::message_t> frames;
    (void)zmq::recv_multipart(socket_, std::back_inserter(frames));
    if (frames.size() != 2) continue;
    const std::string topic = frames[0].to_string();
    if (topic.rfind(prefix_, 0) != 0) continue;
    Received received;
    received.kind = topic.substr(prefix_.size());
    if (!received.message.ParseFromArray(frames[1].data(), static_cast<int>(frames[1].size()))) continue;
    if (!tracker_.accept(received.kind, received.message.header().sequence(), &received.gap)) continue;
    return received;
  }
}

std::string kind_of(const v1::StreamMessage& message) {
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

}  // namespace chute::client
