#include "chuted/server.hpp"

#include <chrono>

#include "chuted/log.hpp"

namespace chute::server {

Server::Server(ServerOptions options)
    : transport_(options), dispatcher_(std::move(options), transport_.admins(), transport_, transport_) {
  log_info("commands on {}, stream on {}, runs in {}, {} thread(s) per run, {} run(s) at once",
           transport_.commands_endpoint(), transport_.stream_endpoint(), dispatcher_.options().run_dir,
           dispatcher_.options().threads, dispatcher_.max_runs());
  dispatcher_.resume_runs();
}

Server::~Server() { shut_down_runs(); }

void Server::serve(const std::atomic<bool>& stop) {
  using namespace std::chrono_literals;
  while (!dispatcher_.shutdown_asked() && !stop.load()) {
    transport_.poll(100ms, dispatcher_);
    if (dispatcher_.any_waiting()) dispatcher_.start_waiting_runs();
  }
  dispatcher_.stop_making();  // StartRuns from a saved state still being made are not started
  shut_down_runs();
  dispatcher_.answer_shutdown();
}

void Server::shut_down_runs() {
  using namespace std::chrono_literals;
  if (shut_down_) return;
  shut_down_ = true;
  dispatcher_.request_shutdown_of_runs();
  for (bool exited = false; !exited;) {
    exited = dispatcher_.runs_exited();
    transport_.drain_internal(exited ? 0ms : 20ms, dispatcher_);
  }
  dispatcher_.join_runs();
}

}  // namespace chute::server
