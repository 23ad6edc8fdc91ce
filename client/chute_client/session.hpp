#pragma once
// What every subcommand shares: endpoints, timeout, output mode, the
// ZeroMQ context, and Ctrl-C.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <ostream>
#include <string>
#include <zmq.hpp>

#include "chute_client/curve_keys.hpp"

namespace chute::client {

struct Session {
  std::string commands = "tcp://127.0.0.1:5555";
  std::string stream = "tcp://127.0.0.1:5556";
  double timeout_s = 10;
  bool json = false;
  bool quiet = false;
  std::ostream* out = nullptr;
  std::ostream* err = nullptr;
  zmq::context_t* context = nullptr;
  CurveClientKeys curve;  // --server-key and --client-key; none: no CURVE

  std::chrono::milliseconds timeout() const {
    return std::chrono::milliseconds(static_cast<long long>(timeout_s * 1000));
  }
};

// How long a subscriber waits for the stream's welcome before it asks for
// the latest messages anyway: the timeout, at most 5 s (a server that does
// not answer is found out by the Status request that follows).
inline std::chrono::milliseconds join_wait(const Session& session) {
  return std::min(session.timeout(), std::chrono::milliseconds(5000));
}

// Set by SIGINT (once the handler is installed) or by a test.
std::atomic<bool>& interrupted();
// SIGINT sets interrupted(); a second Ctrl-C kills as usual.
void install_interrupt_handler();

}  // namespace chute::client
