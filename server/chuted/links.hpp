#pragma once
// The seams between the transport (transport.hpp: sockets, CURVE, framing)
// and what it carries, so that the dispatcher, the runs and the RunMaker
// know no ZeroMQ and can be tested without it.
//
//   transport --RequestHandler--> dispatcher --Clients--> transport
//   run / RunMaker threads --RunLinks--> transport (the I/O thread)
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "chute/v1/commands.pb.h"
#include "chuted/run_loop.hpp"

namespace chute::server {

// What the transport hands on from the command socket and the runs.
class RequestHandler {
 public:
  virtual ~RequestHandler() = default;
  // A request read in full. `user`: the client's public key (Z85) under CURVE, "" without it.
  virtual void handle(const std::string& identity, const v1::Request& request, const std::string& user) = 0;
  // A frame that could not be read as a request: refused with the
  // request_id its head holds (0 when none), naming `field`.
  virtual void refuse(const std::string& identity, std::uint64_t request_id, const std::string& field,
                      const std::string& reason) = 0;
  // The RunMaker has made (or refused) runs: RunMaker::take_made() has more.
  virtual void on_made() = 0;
};

// What the dispatcher needs of the clients' side, on the I/O thread.
class Clients {
 public:
  virtual ~Clients() = default;
  virtual void reply(const std::string& identity, const v1::Reply& reply) = 0;
  // The latest stream message of every topic starting with `prefix`, in
  // topic order (serialised), once every subscription received so far has
  // taken effect: nothing published after it misses their subscribers.
  virtual std::vector<std::string> latest_messages(const std::string& prefix) = 0;
};

// How a run's thread and the RunMaker's thread reach the I/O thread.
class RunLinks {
 public:
  virtual ~RunLinks() = default;
  // The way out of the run `run_id`: made, used and destroyed in the run's own thread.
  virtual std::unique_ptr<RunOutput> output_for(const std::string& run_id) = 0;
  // Made in the RunMaker's thread and called only there: each call tells
  // the I/O thread that RunMaker::take_made() has more (RequestHandler::on_made).
  virtual std::function<void()> made_signal() = 0;
};

}  // namespace chute::server
