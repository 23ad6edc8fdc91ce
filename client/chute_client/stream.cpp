#include "chute_client/stream.hpp"

#include <algorithm>
#include <iterator>
#include <zmq_addon.hpp>  // recv_multipart

#include "chute_client/errors.hpp"

namespace chute::client {

bool GapTracker::accept(const std::string& kind, std::uint64_t sequence, std::optional<Gap>* gap,
                        std::uint64_t instance, std::int64_t step) {
  if (gap) gap->reset();
  const auto known = instance_.find(kind);
  const bool restarted = known != instance_.end() && known->second != instance;
  instance_[kind] = instance;
  if (restarted && last_step_.count(kind)) replayed_until_[kind] = last_step_[kind];
  // The first message of a kind, or the first a restarted server numbered, starts afresh.
  if (!last_.count(kind) || restarted) last_[kind] = sequence - 1;
  std::uint64_t& last = last_[kind];
  if (const auto r = replayed_until_.find(kind); r != replayed_until_.end()) {
    const bool one_per_step = kind == "trace" || kind == "profile";
    if (step < r->second || (one_per_step && step == r->second)) return false;
    replayed_until_.erase(r);
    last = sequence - 1;  // the new instance's numbering, from here
  }
  last_step_[kind] = step;
  if (sequence <= last) return false;
  if (sequence > last + 1) {
    const Gap g{last + 1, sequence - 1};
    gaps_[kind].push_back(g);
    if (gap) *gap = g;
  }
  last = sequence;
  return true;
}

void GapTracker::resume(const std::string& kind, std::uint64_t last_sequence, std::uint64_t instance,
                        std::int64_t last_step) {
  last_[kind] = last_sequence;
  instance_[kind] = instance;
  last_step_[kind] = last_step;
}

StreamClient::StreamClient(zmq::context_t& context, const std::string& endpoint, const std::string& run_id,
                           const CurveClientKeys& curve)
    : socket_(context, zmq::socket_type::sub), prefix_(run_id + "/") {
  socket_.set(zmq::sockopt::linger, 0);
  apply_curve(socket_, curve);
  socket_.set(zmq::sockopt::subscribe, prefix_);
  socket_.set(zmq::sockopt::subscribe, kStreamWelcome);
  try {
    socket_.connect(endpoint);
  } catch (const zmq::error_t& e) {
    throw ClientError(kUsage, "bad stream endpoint " + endpoint + ": " + e.what());
  }
}

std::optional<Received> StreamClient::receive(std::chrono::milliseconds wait) {
  const auto deadline = std::chrono::steady_clock::now() + wait;
  for (;;) {
    auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    if (left.count() < 0) left = std::chrono::milliseconds(0);
    zmq::pollitem_t item{socket_.handle(), 0, ZMQ_POLLIN, 0};
    if (zmq::poll(&item, 1, left) == 0) return std::nullopt;
    std::vector<zmq::message_t> frames;
    (void)zmq::recv_multipart(socket_, std::back_inserter(frames));
    if (frames.size() == 1 && frames[0].to_string() == kStreamWelcome) {
      welcomed_ = true;
      return std::nullopt;
    }
    if (frames.size() != 2) continue;
    const std::string topic = frames[0].to_string();
    if (topic.rfind(prefix_, 0) != 0) continue;
    Received received;
    received.kind = topic.substr(prefix_.size());
    if (!received.message.ParseFromArray(frames[1].data(), static_cast<int>(frames[1].size()))) continue;
    return received;
  }
}

bool StreamClient::wait_welcome(std::chrono::milliseconds wait) {
  const auto deadline = std::chrono::steady_clock::now() + wait;
  while (!welcomed_) {
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) return false;
    if (auto live = receive(left)) pending_.push_back(std::move(*live));
  }
  return true;
}

void StreamClient::take_latest(const v1::Reply& status) {
  std::vector<Received> latest;
  for (const std::string& bytes : status.latest_messages()) {
    Received r;
    if (!r.message.ParseFromString(bytes)) continue;
    r.kind = proto::stream_kind(r.message);
    if (!r.kind.empty()) latest.push_back(std::move(r));
  }
  // In the order they were sent: by step, a status after the others of its
  // step (a FINISHED comes last). Older than anything live that came while
  // waiting for the welcome.
  std::stable_sort(latest.begin(), latest.end(), [](const Received& a, const Received& b) {
    const auto key = [](const Received& r) {
      return std::pair(r.message.header().step(), r.kind == "status");
    };
    return key(a) < key(b);
  });
  pending_.insert(pending_.begin(), std::make_move_iterator(latest.begin()),
                  std::make_move_iterator(latest.end()));
}

std::optional<Received> StreamClient::accepted(Received received) {
  if (!tracker_.accept(received.kind, received.message.header().sequence(), &received.gap,
                       received.message.header().server_instance(), received.message.header().step()))
    return std::nullopt;
  return received;
}

std::optional<Received> StreamClient::next(std::chrono::milliseconds wait) {
  while (!pending_.empty()) {
    Received r = std::move(pending_.front());
    pending_.erase(pending_.begin());
    if (auto a = accepted(std::move(r))) return a;
  }
  const auto deadline = std::chrono::steady_clock::now() + wait;
  for (;;) {
    auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    if (left.count() < 0) left = std::chrono::milliseconds(0);
    std::optional<Received> live = receive(left);
    if (live) {
      if (auto a = accepted(std::move(*live))) return a;
      continue;
    }
    if (std::chrono::steady_clock::now() >= deadline) return std::nullopt;
  }
}

}  // namespace chute::client
