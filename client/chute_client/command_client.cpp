#include "chute_client/command_client.hpp"

#include <iterator>
#include <random>
#include <sstream>
#include <zmq_addon.hpp>  // recv_multipart

#include "chute_client/errors.hpp"

namespace chute::client {

CommandClient::CommandClient(zmq::context_t& context, const std::string& endpoint,
                             std::chrono::milliseconds timeout, const CurveClientKeys& curve)
    : socket_(context, zmq::socket_type::dealer),
      endpoint_(endpoint),
      timeout_(timeout),
      curve_(curve.enabled()) {
  socket_.set(zmq::sockopt::linger, 0);
  apply_curve(socket_, curve);
  // Random start, so that two clients' ids do not collide in a server's log.
  next_id_ = (std::random_device{}() & 0xffffffu) * 1000 + 1;
  try {
    socket_.connect(endpoint);
  } catch (const zmq::error_t& e) {
    throw ClientError(kUsage, "bad commands endpoint " + endpoint + ": " + e.what());
  }
}

v1::Reply CommandClient::call(v1::Request request) {
  if (request.request_id() == 0) request.set_request_id(fresh_id());
  const std::uint64_t id = request.request_id();
  std::string body;
  request.SerializeToString(&body);
  const auto deadline = std::chrono::steady_clock::now() + timeout_;
  auto left = [&] {
    return std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
  };
  // What a user needs when nobody answers: where, how long, what to start.
  const auto unreachable = [&](const std::string& what) {
    std::ostringstream waited;
    waited << std::chrono::duration<double>(timeout_).count();
    return ClientError(
        kUnreachable,
        what + " " + endpoint_ + " within " + waited.str() + " s (--timeout); " +
            (curve_ ? "with CURVE: is this client's public key in the server's --curve-allow, and "
                      "--server-key the server's? "
                    : "") +
            "is chuted running? start it with: chuted --commands " + endpoint_);
  };
  zmq::pollitem_t item{socket_.handle(), 0, ZMQ_POLLOUT, 0};
  if (zmq::poll(&item, 1, std::max(left(), std::chrono::milliseconds(0))) == 0)
    throw unreachable("no connection to the server at");
  socket_.send(zmq::message_t(), zmq::send_flags::sndmore);
  socket_.send(zmq::buffer(body), zmq::send_flags::none);
  for (;;) {
    const auto remaining = left();
    item = {socket_.handle(), 0, ZMQ_POLLIN, 0};
    if (remaining.count() <= 0 || zmq::poll(&item, 1, remaining) == 0)
      throw unreachable("no reply from the server at");
    // [empty delimiter, Reply]; anything else is skipped.
    std::vector<zmq::message_t> frames;
    (void)zmq::recv_multipart(socket_, std::back_inserter(frames));
    if (frames.empty()) continue;
    const zmq::message_t& last = frames.back();
    v1::Reply reply;
    if (!reply.ParseFromArray(last.data(), static_cast<int>(last.size()))) continue;
    // Another id: an abandoned request's late reply. Id 0 on a refusal: a
    // frame the server could not read at all (commands.proto), this one.
    if (reply.request_id() != id && !(reply.request_id() == 0 && !reply.ok())) continue;
    return reply;
  }
}

v1::Reply CommandClient::call_ok(v1::Request request) {
  v1::Reply reply = call(std::move(request));
  check_reply(reply);
  return reply;
}

void check_reply(const v1::Reply& reply) {
  if (reply.ok()) return;
  const auto& error = reply.error();
  std::string message = "server error: ";
  if (!error.field().empty()) message += error.field() + ": ";
  message += error.reason().empty() ? "request refused (no reason given)" : error.reason();
  throw ClientError(kServerError, message, error.transient());
}

}  // namespace chute::client
