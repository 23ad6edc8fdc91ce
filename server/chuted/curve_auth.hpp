#pragma once
// Who may talk to the server beyond loopback: ZeroMQ CURVE on both sockets
// (the server's key pair from a file) and a ZAP handler that admits only
// the client public keys of an allow-list (server/README.md, Authentication).
// An admitted connection's messages carry its public key (Z85) as their
// User-Id, which the server checks for server-wide commands.
#include <atomic>
#include <set>
#include <string>
#include <thread>
#include <zmq.hpp>

namespace chute::server {

// tcp://127.*, tcp://localhost, tcp://[::1], ipc:// and inproc:// reach
// only this machine; anything else (tcp://0.0.0.0, tcp://*, a host's
// address or interface) is beyond loopback.
bool is_loopback(const std::string& endpoint);

// Answers ZAP requests on inproc://zeromq.zap.01 of `context` in a thread
// of its own, from construction to destruction: CURVE clients whose key is
// in `allowed` get status 200 and their key as User-Id, every other
// request 400 (logged, at most 10 lines a second).
class ZapAuthenticator {
 public:
  ZapAuthenticator(zmq::context_t& context, std::set<std::string> allowed);
  ~ZapAuthenticator();
  ZapAuthenticator(const ZapAuthenticator&) = delete;
  ZapAuthenticator& operator=(const ZapAuthenticator&) = delete;

 private:
  void serve();
  zmq::socket_t socket_;
  std::set<std::string> allowed_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace chute::server
