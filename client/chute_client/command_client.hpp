#pragma once
// The command channel: a DEALER socket to the server's ROUTER. Each call
// sends [empty, Request] with a fresh request_id and waits, at most the
// timeout, for [empty, Reply] echoing it (replies to older, abandoned
// requests are skipped).
#include <chrono>
#include <cstdint>
#include <string>
#include <zmq.hpp>

#include "chute/v1/commands.pb.h"
#include "chute_client/curve_keys.hpp"

namespace chute::client {

class CommandClient {
 public:
  CommandClient(zmq::context_t& context, const std::string& endpoint, std::chrono::milliseconds timeout,
                const CurveClientKeys& curve = {});

  // Sets request.request_id unless it has one (a request sent again keeps
  // its id: the server answers a copy of a logged command without applying
  // it twice, commands.proto). Throws ClientError(kUnreachable) on timeout.
  // Does not check reply.ok (see check_reply).
  v1::Reply call(v1::Request request);

  // An id for a request that may be sent more than once.
  std::uint64_t fresh_id() { return next_id_++; }

  // call() and check_reply().
  v1::Reply call_ok(v1::Request request);

  const std::string& endpoint() const { return endpoint_; }

 private:
  zmq::socket_t socket_;
  std::string endpoint_;
  std::chrono::milliseconds timeout_;
  std::uint64_t next_id_;
  bool curve_;
};

// Throws ClientError(kServerError, "<field>: <reason>") for a reply that is
// not ok, transient() when the server said so.
void check_reply(const v1::Reply& reply);

}  // namespace chute::client
