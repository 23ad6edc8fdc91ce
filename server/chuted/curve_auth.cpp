#include "chuted/curve_auth.hpp"

#include <array>
#include <iterator>
#include <vector>
#include <zmq_addon.hpp>

#include "chuted/log.hpp"

namespace chute::server {

bool is_loopback(const std::string& endpoint) {
  for (const char* local : {"tcp://127.", "tcp://localhost:", "tcp://[::1]:", "ipc://", "inproc://"})
    if (endpoint.rfind(local, 0) == 0) return true;
  return false;
}

ZapAuthenticator::ZapAuthenticator(zmq::context_t& context, std::set<std::string> allowed)
    : socket_(context, zmq::socket_type::rep), allowed_(std::move(allowed)) {
  socket_.set(zmq::sockopt::linger, 0);
  socket_.bind("inproc://zeromq.zap.01");  // before any socket of this context handshakes
  thread_ = std::thread([this] { serve(); });
}

ZapAuthenticator::~ZapAuthenticator() {
  stop_.store(true);
  thread_.join();
}

void ZapAuthenticator::serve() {
  using namespace std::chrono_literals;
  RefusalLog refusals;
  while (!stop_.load()) {
    zmq::pollitem_t item{socket_.handle(), 0, ZMQ_POLLIN, 0};
    if (zmq::poll(&item, 1, 100ms) == 0) continue;
    std::vector<zmq::message_t> request;
    if (!zmq::recv_multipart(socket_, std::back_inserter(request))) continue;
    // RFC 27: version, request id, domain, address, identity, mechanism, credentials.
    std::string status = "400", text = "not a ZAP 1.0 CURVE request", user;
    std::string address = request.size() > 3 ? request[3].to_string() : "?";
    if (request.size() >= 7 && request[0].to_string() == "1.0" && request[5].to_string() == "CURVE" &&
        request[6].size() == 32) {
      std::array<char, 41> z85{};
      zmq_z85_encode(z85.data(), static_cast<const std::uint8_t*>(request[6].data()), 32);
      const std::string key(z85.data(), 40);
      if (allowed_.count(key)) {
        status = "200";
        text = "OK";
        user = key;
      } else {
        text = "key not allowed";
        refusals.refused("refused a connection from " + address + ": its key " + key + " is not allowed");
      }
    } else {
      refusals.refused("refused a connection from " + address + ": " + text);
    }
    std::array<zmq::const_buffer, 6> reply{
        zmq::buffer(std::string_view("1.0")),
        zmq::buffer(request.size() > 1 ? request[1].to_string_view() : std::string_view()),
        zmq::buffer(status),
        zmq::buffer(text),
        zmq::buffer(user),
        zmq::const_buffer{}};
    zmq::send_multipart(socket_, reply);
  }
}

}  // namespace chute::server
