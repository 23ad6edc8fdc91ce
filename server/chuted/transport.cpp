#include "chuted/transport.hpp"

#include <fmt/format.h>

#include <array>
#include <stdexcept>
#include <zmq_addon.hpp>

#include "chute_files/key_file.hpp"
#include "chuted/log.hpp"
#include "chuted/request_head.hpp"
#include "chuted/run_publisher.hpp"

namespace chute::server {

namespace {

std::string bind_socket(zmq::socket_t& socket, const std::string& endpoint) {
  socket.bind(endpoint);
  return socket.get(zmq::sockopt::last_endpoint);
}

std::string as_string(const zmq::message_t& m) {
  return std::string(static_cast<const char*>(m.data()), m.size());
}

}  // namespace

Transport::Transport(const ServerOptions& options)
    : max_request_bytes_(options.max_request_bytes),
      context_(1),
      router_(context_, zmq::socket_type::router),
      xpub_(context_, zmq::socket_type::xpub),
      pull_(context_, zmq::socket_type::pull) {
  static std::atomic<int> instances{0};
  inproc_ = "inproc://chuted-runs-" + std::to_string(++instances);
  pull_.set(zmq::sockopt::rcvhwm, 100000);
  pull_.bind(inproc_);
  secure_sockets(options);
  router_.set(zmq::sockopt::linger, 1000);
  commands_endpoint_ = bind_socket(router_, options.commands);
  xpub_.set(zmq::sockopt::sndhwm, 1000);  // a slow subscriber loses messages; nothing waits for it
  xpub_.set(zmq::sockopt::xpub_welcome_msg, kStreamWelcome);  // to every new connection (stream.proto)
  xpub_.set(zmq::sockopt::linger, 0);
  stream_endpoint_ = bind_socket(xpub_, options.stream);
}

void Transport::secure_sockets(const ServerOptions& options) {
  const bool beyond = !is_loopback(options.commands) || !is_loopback(options.stream);
  const std::string outside = !is_loopback(options.commands) ? options.commands : options.stream;
  if (options.curve_key.empty()) {
    if (!options.curve_allow.empty() || !options.admin_keys.empty())
      throw std::runtime_error("--curve-allow and --admin-keys need --curve-key (the server's key pair)");
    if (beyond && !options.insecure_no_auth)
      throw std::runtime_error(outside +
                               " is beyond loopback: give --curve-key and --curve-allow (server/README.md, "
                               "Authentication), or --insecure-no-auth to serve it to anyone who reaches it");
    if (beyond)
      log_warn("--insecure-no-auth: {} and {} take commands from anyone who reaches them, Shutdown included",
               options.commands, options.stream);
    return;
  }
  if (options.curve_allow.empty())
    throw std::runtime_error("--curve-key needs --curve-allow (the client public keys to admit)");
  if (!zmq_has("curve")) throw std::runtime_error("--curve-key: this libzmq was built without CURVE");
  const chute_files::CurveKeyPair keys = chute_files::read_key_file(options.curve_key);
  if (keys.secret_key.empty())
    throw std::runtime_error(options.curve_key + ": holds no secret key (give the key pair, not its .pub)");
  std::set<std::string> admitted;
  for (const auto& key : chute_files::read_public_keys(options.curve_allow)) admitted.insert(key);
  if (!options.admin_keys.empty())
    for (const auto& key : chute_files::read_public_keys(options.admin_keys)) admins_.insert(key);
  admitted.insert(admins_.begin(), admins_.end());
  authenticator_ = std::make_unique<ZapAuthenticator>(context_, admitted);
  const std::array<std::uint8_t, 32> secret = chute_files::key_bytes(keys.secret_key);
  for (zmq::socket_t* socket : {&router_, &xpub_}) {
    socket->set(zmq::sockopt::curve_server, 1);
    socket->set(zmq::sockopt::curve_secretkey, zmq::const_buffer(secret.data(), secret.size()));
    socket->set(zmq::sockopt::zap_domain, "chute");
  }
  log_info("CURVE on both sockets (server key {}): {} client key(s) admitted, {}", keys.public_key,
           admitted.size(),
           admins_.empty() ? std::string("each may shut the server down")
                           : fmt::format("{} of them may shut the server down", admins_.size()));
}

void Transport::poll(std::chrono::milliseconds timeout, RequestHandler& handler) {
  std::vector<zmq::pollitem_t> items = {{router_.handle(), 0, ZMQ_POLLIN, 0},
                                        {xpub_.handle(), 0, ZMQ_POLLIN, 0},
                                        {pull_.handle(), 0, ZMQ_POLLIN, 0}};
  try {
    zmq::poll(items, timeout);
  } catch (const zmq::error_t& e) {
    if (e.num() == EINTR) return;
    throw;
  }
  if (items[2].revents & ZMQ_POLLIN) on_internal(handler);
  if (items[0].revents & ZMQ_POLLIN) on_command(handler);
  if (items[1].revents & ZMQ_POLLIN) on_subscription();
}

void Transport::drain_internal(std::chrono::milliseconds timeout, RequestHandler& handler) {
  for (;;) {
    zmq::pollitem_t item{pull_.handle(), 0, ZMQ_POLLIN, 0};
    zmq::poll(&item, 1, timeout);
    if (!(item.revents & ZMQ_POLLIN)) return;
    on_internal(handler);
  }
}

void Transport::on_command(RequestHandler& handler) {
  std::vector<zmq::message_t> frames;
  if (!zmq::recv_multipart(router_, std::back_inserter(frames), zmq::recv_flags::dontwait)) return;
  if (frames.empty()) return;
  const std::string identity = as_string(frames[0]);
  if (frames.size() != 3 || frames[1].size() != 0) {
    handler.refuse(identity, 0, "frames",
                   "expected an empty delimiter frame and one chute.v1.Request frame, got " +
                       std::to_string(frames.size() - 1) + " frame(s)");
    return;
  }
  // A frame that cannot be read in full is refused naming the request_id
  // that its head holds, where it holds one, so that the client can match it.
  const auto head_id = [&] { return request_id_of(frames[2].data(), frames[2].size()).value_or(0); };
  if (static_cast<long long>(frames[2].size()) > max_request_bytes_) {
    handler.refuse(identity, head_id(), "request",
                   fmt::format("{} bytes, more than max-request-bytes ({}): not read", frames[2].size(),
                               max_request_bytes_));
    return;
  }
  v1::Request request;
  if (!request.ParseFromArray(frames[2].data(), static_cast<int>(frames[2].size()))) {
    handler.refuse(identity, head_id(), "request", "the payload does not parse as a chute.v1.Request");
    return;
  }
  // Set by the ZAP handler (curve_auth.cpp) for an admitted CURVE client.
  const char* user = zmq_msg_gets(frames[2].handle(), "User-Id");
  handler.handle(identity, request, user ? user : "");
}

void Transport::on_subscription() {
  // Read and dropped: a subscriber joins through the welcome and Status
  // {latest} (stream.proto), so no subscription makes the server send
  // anything, and no subscriber's behaviour reaches another's stream.
  zmq::message_t m;
  while (xpub_.recv(m, zmq::recv_flags::dontwait)) {
  }
}

void Transport::on_internal(RequestHandler& handler) {
  for (int i = 0; i < 1000; ++i) {
    std::vector<zmq::message_t> frames;
    if (!zmq::recv_multipart(pull_, std::back_inserter(frames), zmq::recv_flags::dontwait)) return;
    if (frames.size() == 3 && as_string(frames[0]) == "S") {
      // Numbered and serialised by the run (run_publisher.hpp): only forwarded here.
      cache_.remember(as_string(frames[1]), frames[2]);
      std::array<zmq::message_t, 2> out{std::move(frames[1]), std::move(frames[2])};
      zmq::send_multipart(xpub_, out, zmq::send_flags::dontwait);
    } else if (frames.size() == 1 && as_string(frames[0]) == "M") {
      handler.on_made();
    } else if (frames.size() == 3 && as_string(frames[0]) == "R") {
      std::array<zmq::const_buffer, 3> out{zmq::buffer(frames[1].data(), frames[1].size()),
                                           zmq::const_buffer{},
                                           zmq::buffer(frames[2].data(), frames[2].size())};
      zmq::send_multipart(router_, out, zmq::send_flags::dontwait);
    }
  }
}

void Transport::reply(const std::string& identity, const v1::Reply& reply) {
  const std::string bytes = reply.SerializeAsString();
  std::array<zmq::const_buffer, 3> frames{zmq::buffer(identity), zmq::const_buffer{}, zmq::buffer(bytes)};
  zmq::send_multipart(router_, frames, zmq::send_flags::dontwait);
}

std::vector<std::string> Transport::latest_messages(const std::string& prefix) {
  on_subscription();
  std::vector<std::string> out;
  for (auto& [topic, bytes] : cache_.latest_matching(prefix)) out.push_back(std::move(bytes));
  return out;
}

std::unique_ptr<RunOutput> Transport::output_for(const std::string& run_id) {
  return std::make_unique<RunPublisher>(context_, inproc_, run_id, instance_);
}

std::function<void()> Transport::made_signal() {
  // Its own socket, for the RunMaker's thread: "M" says that take_made() has more.
  auto push = std::make_shared<zmq::socket_t>(context_, zmq::socket_type::push);
  push->set(zmq::sockopt::linger, 0);
  push->connect(inproc_);
  return [push] { push->send(zmq::str_buffer("M"), zmq::send_flags::dontwait); };
}

}  // namespace chute::server
