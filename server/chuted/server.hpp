#pragma once
// chuted's I/O thread: the transport (sockets, CURVE, framing) and the
// dispatcher (what each request means) put together, and the loop that
// serves until a Shutdown or a signal, then checkpoints every run.
#include <atomic>
#include <string>

#include "chuted/dispatcher.hpp"
#include "chuted/options.hpp"
#include "chuted/transport.hpp"

namespace chute::server {

class Server {
 public:
  // Binds both sockets ("tcp://127.0.0.1:*" picks a free port) and resumes
  // every unfinished run found in the run directory.
  explicit Server(ServerOptions options);
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  const std::string& commands_endpoint() const { return transport_.commands_endpoint(); }
  const std::string& stream_endpoint() const { return transport_.stream_endpoint(); }

  // Serves until a Shutdown command or `stop` turns true; then checkpoints
  // every run (leaving it unfinished) and returns.
  void serve(const std::atomic<bool>& stop);

 private:
  // Every run checkpoints and leaves itself unfinished; what they push
  // meanwhile is forwarded, so that none blocks on a full queue.
  void shut_down_runs();

  Transport transport_;    // first made, last gone: the runs' way out
  Dispatcher dispatcher_;  // its runs and RunMaker use transport_
  bool shut_down_ = false;
};

}  // namespace chute::server
