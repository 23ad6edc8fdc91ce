#pragma once
// What the server does with a request, knowing no transport: the check of
// the request, one handler per request kind (StartRun, Shutdown, Status,
// and the commands to a run), admission by the server's limits, the runs
// resumed from the run directory, and the refusals (logged at a bounded
// rate). It answers through Clients and gives its runs RunLinks
// (links.hpp), so that it is tested without sockets. Owned by the I/O thread.
#include <cstdint>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "chute_eventlog/event_log.hpp"
#include "chuted/links.hpp"
#include "chuted/log.hpp"
#include "chuted/options.hpp"
#include "chuted/rank_launcher.hpp"
#include "chuted/run_maker.hpp"
#include "chuted/run_registry.hpp"

namespace chute::server {

class Dispatcher : public RequestHandler {
 public:
  // `admins`: the User-Ids that may shut the server down (empty: all).
  // Memory limits of 0 in `options` become their share of the machine's.
  // `clients` and `links` outlive the dispatcher.
  Dispatcher(ServerOptions options, std::set<std::string> admins, Clients& clients, RunLinks& links);
  ~Dispatcher() override;
  Dispatcher(const Dispatcher&) = delete;
  Dispatcher& operator=(const Dispatcher&) = delete;

  const ServerOptions& options() const { return options_; }
  int max_runs() const { return registry_.max_runs(); }

  // Lists the ended runs of the run directory and queues the unfinished
  // ones to resume (removing the leftovers of runs whose making a crash cut short).
  void resume_runs();

  void handle(const std::string& identity, const v1::Request& request, const std::string& user) override;
  void refuse(const std::string& identity, std::uint64_t request_id, const std::string& field,
              const std::string& reason) override;
  void on_made() override;
  // A refusal that may not hold later: the disk was full (Error.transient).
  void refuse_for_now(const std::string& identity, std::uint64_t request_id, const std::string& field,
                      const std::string& reason);

  // Starts queued runs while fewer than max_runs() integrate.
  void start_waiting_runs() { registry_.start_waiting(); }
  bool any_waiting() const { return registry_.any_waiting(); }
  bool shutdown_asked() const { return shutdown_asked_; }

  // Shutting down, in this order: the StartRuns still being made are
  // refused; every run is asked to checkpoint and leave itself unfinished
  // (runs_exited() turns true once they have); join_runs(); then the
  // Shutdown request is answered.
  void stop_making();
  void request_shutdown_of_runs();
  bool runs_exited() const { return registry_.all_exited(); }
  void join_runs();
  void answer_shutdown();

 private:
  void refuse_with(const std::string& identity, std::uint64_t request_id, const std::string& field,
                   const std::string& reason, bool transient);
  // One handler per request kind.
  void on_start_run(const std::string& identity, const v1::Request& request, scenefile::RunConfig config);
  void on_shutdown(const std::string& identity, const v1::Request& request, const std::string& user);
  void on_status(const std::string& identity, const v1::Request& request);
  void on_run_command(const std::string& identity, const v1::Request& request);

  // Why a run of `particles` that needs `needs` would exceed the particle
  // limits, max-run-memory, or with the runs not ended max-total-memory:
  // the field to blame and the reason. Both ways of starting a run admit by it.
  std::optional<std::pair<std::string, std::string>> over_limits(std::int64_t particles,
                                                                 std::int64_t processes,
                                                                 const RunNeeds& needs) const;
  // A setup with the next run id and what the StartRun says of the run.
  RunSetup new_setup(const v1::StartRun& start);
  // Renames the made folder into place, adds the run and answers.
  void admit(const std::string& identity, const v1::Request& request, RunSetup setup,
             const std::string& making_dir);
  void list_ended_run(const std::string& id, const RunPaths& paths);
  // A run's setup from its folder and its log (whose first record is its StartRun).
  RunSetup setup_from_disk(const std::string& id, const RunPaths& paths, const eventlog::EventLog& log) const;
  void ok(const std::string& identity, const v1::Request& request, std::int64_t effective_step);

  ServerOptions options_;
  std::set<std::string> admins_;
  Clients& clients_;
  RunLinks& links_;
  RankLauncher launcher_;  // for runs on MPI processes, from options_
  RunRegistry registry_;
  std::unique_ptr<RunMaker> maker_;  // StartRuns from saved states, off this thread
  long next_run_ = 1;
  bool shutdown_asked_ = false;
  std::vector<std::pair<std::string, v1::Reply>> shutdown_replies_;
  RefusalLog refusals_;  // a flood of bad requests does not flood the log
};

// max-runs, or the machine's cores divided by the threads per run (at least 1).
int max_runs_of(const ServerOptions& options);

}  // namespace chute::server
