#pragma once
// Helpers of the server suites that talk ZeroMQ: a DEALER client and a SUB
// subscriber with timeouts, free loopback ports and the real chuted as a
// child process (CHUTED_PATH); with service_requests.hpp's scene and requests.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <optional>
#include <random>
#include <string>
#include <thread>
#include <utility>
#include <vector>
#include <zmq.hpp>
#include <zmq_addon.hpp>

#include "chute/v1/commands.pb.h"
#include "chute/v1/stream.pb.h"
#include "service_requests.hpp"

namespace server_test {

using namespace std::chrono_literals;
namespace v1 = chute::v1;

// Under a sanitizer the project's code runs 5-40 times slower (and the
// sanitizer runs share the machine): a wall-time bound of a test is this
// many times longer there, as ctest's limits are (tests/CMakeLists.txt).
#ifdef CHUTE_SANITIZE
inline constexpr int kSanitizerSlowdown = 10;
#else
inline constexpr int kSanitizerSlowdown = 1;
#endif

class Client {
 public:
  Client(zmq::context_t& ctx, const std::string& endpoint) : socket_(ctx, zmq::socket_type::dealer) {
    socket_.set(zmq::sockopt::linger, 0);
    socket_.connect(endpoint);
  }
  void send_frames(const std::vector<std::string>& frames) {
    std::vector<zmq::const_buffer> b;
    for (const auto& f : frames) b.push_back(zmq::buffer(f));
    zmq::send_multipart(socket_, b);
  }
  void send(const v1::Request& r) { send_frames({"", r.SerializeAsString()}); }
  std::optional<v1::Reply> receive(std::chrono::milliseconds timeout = 20000ms) {
    zmq::pollitem_t item{socket_.handle(), 0, ZMQ_POLLIN, 0};
    zmq::poll(&item, 1, timeout);
    if (!(item.revents & ZMQ_POLLIN)) return std::nullopt;
    std::vector<zmq::message_t> frames;
    (void)zmq::recv_multipart(socket_, std::back_inserter(frames));
    if (frames.size() != 2 || frames[0].size() != 0) return std::nullopt;
    v1::Reply reply;
    if (!reply.ParseFromArray(frames[1].data(), static_cast<int>(frames[1].size()))) return std::nullopt;
    return reply;
  }
  v1::Reply request(v1::Request r, std::uint64_t id) {
    r.set_request_id(id);
    send(r);
    auto reply = receive();
    if (!reply) {
      ADD_FAILURE() << "no reply to request " << id;
      return {};
    }
    EXPECT_EQ(reply->request_id(), id);
    return *reply;
  }

 private:
  zmq::socket_t socket_;
};

struct Received {
  std::string topic;
  v1::StreamMessage message;
};

class Subscriber {
 public:
  Subscriber(zmq::context_t& ctx, const std::string& endpoint, const std::string& prefix)
      : socket_(ctx, zmq::socket_type::sub) {
    socket_.set(zmq::sockopt::linger, 0);
    socket_.set(zmq::sockopt::subscribe, prefix);
    socket_.connect(endpoint);
  }
  // Receives until `done` holds for a message (returned) or the timeout passes.
  std::optional<Received> wait_for(const std::function<bool(const Received&)>& done,
                                   std::chrono::milliseconds timeout = 60000ms) {
    const auto until = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < until) {
      zmq::pollitem_t item{socket_.handle(), 0, ZMQ_POLLIN, 0};
      zmq::poll(&item, 1, 100ms);
      if (!(item.revents & ZMQ_POLLIN)) continue;
      std::vector<zmq::message_t> frames;
      (void)zmq::recv_multipart(socket_, std::back_inserter(frames));
      if (frames.size() != 2) continue;
      Received r;
      r.topic = frames[0].to_string();
      if (!r.message.ParseFromArray(frames[1].data(), static_cast<int>(frames[1].size()))) continue;
      seen.push_back(r);
      if (done(r)) return r;
    }
    return std::nullopt;
  }
  std::vector<Received> seen;

 private:
  zmq::socket_t socket_;
};

// Two distinct free ports (both held while asking, so they differ).
inline std::pair<std::string, std::string> free_endpoints() {
  // A context of its own: its destructor waits until both sockets are
  // closed and the ports released. Sockets closed in the caller's context
  // unbind asynchronously, and a client connecting in that context in the
  // meantime could reach the dying probe instead of chuted and lose its
  // first request.
  zmq::context_t probe;
  zmq::socket_t a(probe, zmq::socket_type::rep), b(probe, zmq::socket_type::rep);
  a.bind("tcp://127.0.0.1:*");
  b.bind("tcp://127.0.0.1:*");
  std::pair<std::string, std::string> endpoints{a.get(zmq::sockopt::last_endpoint),
                                                b.get(zmq::sockopt::last_endpoint)};
  a.close();
  b.close();
  probe.close();
  return endpoints;
}

// A port p with p and p + 1 both free on loopback: chutectl's --servers
// host:port names a server's commands port and its stream port, the next.
inline int free_port_pair() {
  for (int attempt = 0; attempt < 50; ++attempt) {
    zmq::context_t probe;  // of its own, as in free_endpoints
    zmq::socket_t a(probe, zmq::socket_type::rep), b(probe, zmq::socket_type::rep);
    a.bind("tcp://127.0.0.1:*");
    const std::string last = a.get(zmq::sockopt::last_endpoint);
    const int port = std::stoi(last.substr(last.rfind(':') + 1));
    try {
      b.bind("tcp://127.0.0.1:" + std::to_string(port + 1));
    } catch (const zmq::error_t&) {
      continue;
    }
    return port;
  }
  ADD_FAILURE() << "no two adjacent free ports";
  return 0;
}

// The real chuted as a child process, with further options `extra`;
// killed (SIGKILL) when destroyed. Its stderr goes to `stderr_file` if given.
class Chuted {
 public:
  Chuted(const std::string& commands, const std::string& stream, const std::string& run_dir,
         const std::vector<std::string>& extra = {},
         const char* path
#ifdef CHUTED_PATH
         = CHUTED_PATH
#else
         = nullptr
#endif
         ,
         const std::string& stderr_file = "") {
    std::vector<std::string> argv{path, "--commands", commands, "--stream", stream, "--run-dir", run_dir};
    argv.insert(argv.end(), extra.begin(), extra.end());
    pid_ = ::fork();
    if (pid_ == 0) {
      if (!stderr_file.empty() && !std::freopen(stderr_file.c_str(), "w", stderr)) std::_Exit(126);
      std::vector<char*> args;
      for (auto& a : argv) args.push_back(a.data());
      args.push_back(nullptr);
      ::execv(path, args.data());
      std::_Exit(127);
    }
  }
  ~Chuted() {
    if (pid_ > 0) kill(SIGKILL);
  }
  pid_t pid() const { return pid_; }
  int kill(int signal) {
    ::kill(pid_, signal);
    return wait();
  }
  int wait() {
    int status = 0;
    ::waitpid(pid_, &status, 0);
    pid_ = -1;
    return status;
  }

 private:
  pid_t pid_ = -1;
};

}  // namespace server_test
