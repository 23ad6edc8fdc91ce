#include "chuted/run_publisher.hpp"

#include <array>
#include <zmq_addon.hpp>

#include "chute_proto/stream_topics.hpp"

namespace chute::server {

RunPublisher::RunPublisher(zmq::context_t& context, const std::string& inproc_endpoint, std::string run_id,
                           std::uint64_t server_instance)
    : push_(context, zmq::socket_type::push), run_id_(std::move(run_id)), instance_(server_instance) {
  push_.set(zmq::sockopt::sndhwm, 100000);
  push_.set(zmq::sockopt::linger, 0);
  push_.connect(inproc_endpoint);
}

void RunPublisher::stream(v1::StreamMessage& message) {
  const std::string kind = proto::stream_kind(message);
  message.mutable_header()->set_sequence(++sequence_[kind]);
  message.mutable_header()->set_server_instance(instance_);
  const std::string topic = proto::stream_topic(run_id_, kind);
  const std::string bytes = message.SerializeAsString();
  std::array<zmq::const_buffer, 3> frames{zmq::str_buffer("S"), zmq::buffer(topic), zmq::buffer(bytes)};
  zmq::send_multipart(push_, frames, zmq::send_flags::dontwait);
}

void RunPublisher::reply(const std::string& identity, const v1::Reply& reply) {
  if (identity.empty()) return;
  const std::string bytes = reply.SerializeAsString();
  std::array<zmq::const_buffer, 3> frames{zmq::str_buffer("R"), zmq::buffer(identity), zmq::buffer(bytes)};
  zmq::send_multipart(push_, frames);
}

}  // namespace chute::server
