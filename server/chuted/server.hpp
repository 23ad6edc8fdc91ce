#pragma once
// The I/O thread: owns the ROUTER (commands), the XPUB (stream) and the
// inproc PULL that the run threads push stream messages and replies into.
// Protobuf meets the engine's types here, through scenefile (RunConfig).
#include <atomic>
#include <deque>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <zmq.hpp>

#include "chuted/curve_auth.hpp"
#include "chuted/log.hpp"
#include "chuted/options.hpp"
#include "chuted/run.hpp"
#include "chuted/run_maker.hpp"
#include "chuted/stream_cache.hpp"

namespace chute::server {

class Server {
 public:
  // Binds both sockets ("tcp://127.0.0.1:*" picks a free port) and resumes
  // every unfinished run found in the run directory.
  explicit Server(ServerOptions options);
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  const std::string& commands_endpoint() const { return commands_endpoint_; }
  const std::string& stream_endpoint() const { return stream_endpoint_; }

  // Serves until a Shutdown command or `stop` turns true; then checkpoints
  // every run (leaving it unfinished) and returns.
  void serve(const std::atomic<bool>& stop);

 private:
  void on_command();
  void on_subscription();
  void on_internal();
  // `user`: the client's public key (Z85) under CURVE, "" without it.
  void handle(const std::string& identity, const v1::Request& request, const std::string& user);
  // CURVE on both sockets and the ZAP handler, or the check that nothing is
  // bound beyond loopback without them; before the sockets are bound.
  void secure_sockets();
  void start_run(const std::string& identity, const v1::Request& request, scenefile::RunConfig config);
  // Why a run of `particles` would exceed max-particles or, with the runs
  // not ended, max-total-particles; nothing when it fits.
  std::optional<std::string> over_particle_limits(std::int64_t particles) const;
  // Why a run of `particles` that needs `needs` would exceed the particle
  // limits, max-run-memory, or with the runs not ended max-total-memory:
  // the field to blame and the reason. Both ways of starting a run admit by it.
  std::optional<std::pair<std::string, std::string>> over_limits(std::int64_t particles,
                                                                 const RunNeeds& needs) const;
  // A setup with the next run id and what the StartRun says of the run.
  RunSetup new_setup(const v1::StartRun& start);
  // The runs the RunMaker has made from saved states: admitted or refused, and answered.
  void on_made();
  // Renames the made folder into place, adds the run and answers.
  void admit(const std::string& identity, const v1::Request& request, RunSetup setup,
             const std::string& making_dir);
  // Starts queued runs, in the order accepted, while fewer than max_runs() run.
  void start_waiting_runs();
  int max_runs() const;
  void resume_runs();
  void list_ended_run(const std::string& id, const RunPaths& paths);
  // A run's setup from its folder and its log (whose first record is its StartRun).
  RunSetup setup_from_disk(const std::string& id, const RunPaths& paths, const eventlog::EventLog& log) const;
  void send_reply(const std::string& identity, const v1::Reply& reply);
  void send_error(const std::string& identity, std::uint64_t request_id, const std::string& field,
                  const std::string& reason);
  void publish(const std::string& bytes);
  void shut_down_runs();

  ServerOptions options_;
  zmq::context_t context_;
  std::unique_ptr<ZapAuthenticator> authenticator_;  // with CURVE: admits the allowed keys
  std::set<std::string> admins_;                     // User-Ids that may shut the server down; empty: all
  zmq::socket_t router_, xpub_, pull_;
  std::string commands_endpoint_, stream_endpoint_, inproc_;
  std::unique_ptr<RunMaker> maker_;  // StartRuns from saved states, off this thread
  StreamCache cache_;
  std::uint64_t instance_ = new_server_instance();  // StreamHeader.server_instance
  std::map<std::string, std::unique_ptr<Run>> runs_;
  std::deque<std::string> waiting_;  // queued runs, first to start first
  long next_run_ = 1;
  bool shutdown_asked_ = false;
  std::vector<std::pair<std::string, v1::Reply>> shutdown_replies_;
  RefusalLog refusals_;  // a flood of bad requests does not flood the log
};

}  // namespace chute::server
