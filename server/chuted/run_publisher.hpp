#pragma once
// A run's way out: an inproc PUSH socket to the I/O thread, created and
// used only in the run's thread. Stream messages are numbered (per kind,
// from 1, with the server's instance) and serialised here, so that the I/O
// thread only forwards bytes and keeps the latest of each topic: a large
// profile frame never costs the thread that answers Status.
//
// Inproc messages to the I/O thread:  "S", topic, StreamMessage (numbered)
//                                     "R", client identity, Reply
#include <cstdint>
#include <map>
#include <string>
#include <zmq.hpp>

#include "chute/v1/commands.pb.h"
#include "chute/v1/stream.pb.h"
#include "chuted/run_loop.hpp"

namespace chute::server {

class RunPublisher : public RunOutput {
 public:
  RunPublisher(zmq::context_t& context, const std::string& inproc_endpoint, std::string run_id,
               std::uint64_t server_instance);

  // Numbers and sends `message`; dropped rather than waited for when the
  // I/O thread lags far behind (the gap shows in the sequence numbers).
  void stream(v1::StreamMessage& message) override;
  // Sends a reply to the client `identity` ("": nobody asked; nothing is sent).
  void reply(const std::string& identity, const v1::Reply& reply) override;

 private:
  zmq::socket_t push_;
  std::string run_id_;
  std::uint64_t instance_;
  std::map<std::string, std::uint64_t> sequence_;  // by kind
};

}  // namespace chute::server
