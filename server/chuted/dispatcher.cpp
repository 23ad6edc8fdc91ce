#include "chuted/dispatcher.hpp"

#include <algorithm>
#include <filesystem>
#include <limits>
#include <sstream>
#include <thread>

#include "chute_proto/stream_topics.hpp"
#include "chute_scenefile/scene_file.hpp"
#include "chute_scenejson/scene_json.hpp"
#include "chuted/admission.hpp"
#include "chuted/request_check.hpp"
#include "chuted/run_dir.hpp"
#include "chuted/run_origin.hpp"
#include "chuted/run_replay.hpp"

namespace chute::server {

namespace {

ServerOptions with_memory_limits(ServerOptions options) {
  const std::int64_t machine = physical_memory_bytes();
  const long long unlimited = std::numeric_limits<long long>::max();
  if (options.max_run_memory == 0) options.max_run_memory = machine > 0 ? machine / 2 : unlimited;
  if (options.max_total_memory == 0) options.max_total_memory = machine > 0 ? machine / 4 * 3 : unlimited;
  return options;
}

// How this server starts the MPI jobs of runs on several processes.
RankLauncher launcher_of(const ServerOptions& options) {
  RankLauncher l;
  l.mpirun = options.mpirun;
  std::istringstream args(options.mpirun_args);
  for (std::string a; args >> a;) l.mpirun_args.push_back(a);
  std::error_code ec;
  l.program = !options.ranks_program.empty()
                  ? options.ranks_program
                  : rank_program_beside(std::filesystem::read_symlink("/proc/self/exe", ec).string());
  l.link_address = options.rank_link_address;
  l.threads = options.threads;
  return l;
}

}  // namespace

int max_runs_of(const ServerOptions& options) {
  if (options.max_runs > 0) return options.max_runs;
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  return std::max(1, static_cast<int>(cores) / std::max(1, options.threads));
}

Dispatcher::Dispatcher(ServerOptions options, std::set<std::string> admins, Clients& clients, RunLinks& links)
    : options_(with_memory_limits(std::move(options))),
      admins_(std::move(admins)),
      clients_(clients),
      links_(links),
      launcher_(launcher_of(options_)),
      registry_(max_runs_of(options_)) {
  std::filesystem::create_directories(options_.run_dir);
  next_run_ = next_run_number(options_.run_dir);
  maker_ = std::make_unique<RunMaker>(links_, options_.run_dir);
  log_info("limits: {} particles per run, {} in all; {} per run, {} in all (estimated before a run is built)",
           options_.max_particles, options_.max_total_particles, format_bytes(options_.max_run_memory),
           format_bytes(options_.max_total_memory));
}

Dispatcher::~Dispatcher() {
  // Whoever owns the dispatcher shuts it down first (Server::shut_down);
  // this only makes sure that no thread outlives it.
  (void)maker_->stop();
  registry_.request_shutdown();
  registry_.join();
}

void Dispatcher::resume_runs() {
  // Runs whose making a crash cut short were never acknowledged.
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(options_.run_dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.ends_with(kMakingSuffix)) {
      log_warn("{}: a run whose making was cut short (never acknowledged), removed", name);
      std::filesystem::remove_all(entry.path(), ec);
    }
  }
  for (const auto& id : list_runs(options_.run_dir)) {
    const RunPaths paths = run_paths(options_.run_dir, id);
    if (exists(paths.finished)) {
      list_ended_run(id, paths);
      continue;
    }
    if (!exists(paths.scene) || !exists(paths.events)) {
      log_warn("{}: no scene.json or events.log, left alone", id);
      continue;
    }
    try {
      auto log = std::make_unique<eventlog::EventLogWriter>(paths.events);
      RunSetup setup = setup_from_disk(id, paths, log->recovered());
      resume_from_log(setup, std::move(log));
      registry_.add(std::make_unique<Run>(std::move(setup), links_));  // in the order they were accepted
      log_info("{}: resuming", id);
    } catch (const std::exception& e) {
      log_error("{}: cannot resume: {}", id, e.what());
    }
  }
  start_waiting_runs();
}

RunSetup Dispatcher::setup_from_disk(const std::string& id, const RunPaths& paths,
                                     const eventlog::EventLog& log) const {
  if (log.records.empty() || log.records.front().command().command_case() != v1::Request::kStartRun)
    throw std::runtime_error("the event log does not start with StartRun");
  RunSetup setup;
  setup.id = id;
  setup.paths = paths;
  setup.config = scenefile::load_scene_file(paths.scene);
  setup.scene = scenefile::to_proto(setup.config);
  const auto& start = log.records.front().command().start_run();
  if (start.has_run_time()) setup.run_time = start.run_time();
  setup.hold_at_start = start.hold_at_start();
  setup.label = start.label();
  setup.origin = log.records.front().origin();
  setup.omp_threads = options_.threads;
  setup.launcher = launcher_;
  setup.needs = estimate_needs(setup.config);
  return setup;
}

void Dispatcher::list_ended_run(const std::string& id, const RunPaths& paths) {
  try {
    const eventlog::EventLog log = eventlog::read_event_log(paths.events);
    RunSetup setup = setup_from_disk(id, paths, log);
    setup.logged.add_all(log.records);  // so that a copy sent again is answered as its first
    auto run = std::make_unique<Run>(std::move(setup), links_);
    run->mark_ended(parse_ended_marker(read_file(paths.finished)));
    registry_.add(std::move(run), /*queued=*/false);
  } catch (const std::exception& e) {
    log_warn("{}: ended, but cannot be listed: {}", id, e.what());
  }
}

void Dispatcher::handle(const std::string& identity, const v1::Request& request, const std::string& user) {
  scenefile::RunConfig config;
  if (auto error = check_request(request, &config))
    return refuse(identity, request.request_id(), error->field, error->reason);
  switch (request.command_case()) {
    case v1::Request::kStartRun:
      return on_start_run(identity, request, std::move(config));
    case v1::Request::kShutdown:
      return on_shutdown(identity, request, user);
    case v1::Request::kStatus:
      return on_status(identity, request);
    default:
      return on_run_command(identity, request);
  }
}

void Dispatcher::ok(const std::string& identity, const v1::Request& request, std::int64_t effective_step) {
  v1::Reply reply;
  reply.set_request_id(request.request_id());
  reply.set_ok(true);
  reply.set_effective_step(effective_step);
  clients_.reply(identity, reply);
}

void Dispatcher::on_shutdown(const std::string& identity, const v1::Request& request,
                             const std::string& user) {
  if (!admins_.empty() && !admins_.count(user))
    return refuse(identity, request.request_id(), "shutdown",
                  "needs an administrator key (--admin-keys); this client's is " +
                      (user.empty() ? std::string("none") : user));
  // Answered once every run has checkpointed (answer_shutdown).
  v1::Reply reply;
  reply.set_request_id(request.request_id());
  reply.set_ok(true);
  shutdown_replies_.emplace_back(identity, reply);
  shutdown_asked_ = true;
}

void Dispatcher::on_status(const std::string& identity, const v1::Request& request) {
  const std::string id = target_run_id(request);
  if (!id.empty() && !registry_.find(id))
    return refuse(identity, request.request_id(), "status.run_id", "no run " + id + " on this server");
  v1::Reply reply;
  reply.set_request_id(request.request_id());
  for (v1::RunInfo& info : registry_.infos(id)) *reply.add_runs() = std::move(info);
  if (request.status().latest() && !id.empty())
    for (const std::string& bytes : clients_.latest_messages(proto::stream_topic(id, "")))
      reply.add_latest_messages(bytes);
  reply.set_ok(true);
  clients_.reply(identity, reply);
}

void Dispatcher::on_run_command(const std::string& identity, const v1::Request& request) {
  const std::string field = command_name(request) + ".run_id";
  const std::string id = target_run_id(request);
  Run* run = registry_.find(id);
  if (!run) return refuse(identity, request.request_id(), field, "no run " + id + " on this server");
  if (run->ended() || run->exited()) {
    // A copy of a request the run logged (its reply lost while the run went
    // on to its end) is answered as the first was; anything else is refused.
    if (const auto logged = run->logged_step(request)) return ok(identity, request, *logged);
    return refuse(identity, request.request_id(), field, id + " has ended");
  }
  if (run->started()) return run->submit({identity, request});
  if (request.command_case() != v1::Request::kStop || request.has_at_step() || request.has_at_time())
    return clients_.reply(identity, run->log_while_queued(request));  // waits in its queue
  // A queued run stopped now ends without ever starting.
  try {
    run->stop_queued(request);
  } catch (const std::exception& e) {
    return refuse(identity, request.request_id(), field,
                  std::string("could not stop the queued run: ") + e.what());
  }
  log_info("{}: stopped while queued", id);
  start_waiting_runs();
  ok(identity, request, run->info().step());
}

std::optional<std::pair<std::string, std::string>> Dispatcher::over_limits(std::int64_t particles,
                                                                           std::int64_t processes,
                                                                           const RunNeeds& needs) const {
  const std::string processes_field = "start_run.scene.processes";
  if (processes > 1 && launcher_.program.empty())
    return std::pair{processes_field,
                     "this server runs nothing on MPI processes: no chute-ranks beside chuted (give "
                     "--ranks-program)"};
  if (processes > registry_.max_runs())
    return std::pair{processes_field,
                     fmt::format("{} MPI processes, more than the {} slots (max-runs) of this server; each "
                                 "process takes one",
                                 processes, registry_.max_runs())};
  const std::string particle_field = "start_run.scene.pile_count";
  if (particles > options_.max_particles)
    return std::pair{particle_field, fmt::format("{} particles, more than max-particles ({}) of this server",
                                                 particles, options_.max_particles)};
  const std::int64_t other_particles = registry_.particles_not_ended();
  if (other_particles + particles > options_.max_total_particles)
    return std::pair{particle_field, fmt::format("{} particles, with the {} of the runs not ended more than "
                                                 "max-total-particles ({}) of this server",
                                                 particles, other_particles, options_.max_total_particles)};
  const std::int64_t bytes = needs.memory_bytes();
  if (bytes > options_.max_run_memory)
    return std::pair{needs.dominant_field(),
                     fmt::format("the run would need about {}; more than max-run-memory ({}) of this server",
                                 needs.breakdown(), format_bytes(options_.max_run_memory))};
  const std::int64_t other_bytes = registry_.memory_not_ended();
  if (other_bytes + bytes > options_.max_total_memory)
    return std::pair{
        needs.dominant_field(),
        fmt::format("the run would need about {}; with the {} of the runs not ended more than "
                    "max-total-memory ({}) of this server",
                    needs.breakdown(), format_bytes(other_bytes), format_bytes(options_.max_total_memory))};
  return std::nullopt;
}

RunSetup Dispatcher::new_setup(const v1::StartRun& start) {
  RunSetup setup;
  setup.id = run_id_for(next_run_++);
  setup.paths = run_paths(options_.run_dir, setup.id);
  if (start.has_run_time()) setup.run_time = start.run_time();
  setup.hold_at_start = start.hold_at_start();
  setup.label = start.label();
  setup.omp_threads = options_.threads;
  setup.launcher = launcher_;
  return setup;
}

void Dispatcher::on_start_run(const std::string& identity, const v1::Request& request,
                              scenefile::RunConfig config) {
  const v1::StartRun& start = request.start_run();
  if (start.origin_case() != v1::StartRun::ORIGIN_NOT_SET) {
    // Reading and writing the saved state may take seconds: made by the
    // RunMaker, admitted and answered in on_made().
    maker_->submit({identity, request, std::move(config), new_setup(start)});
    return;
  }
  const RunNeeds needs = estimate_needs(config);
  if (auto refusal = over_limits(config.scene.pile_count, config.processes, needs))
    return refuse(identity, request.request_id(), refusal->first, refusal->second);
  if (auto full = disk_refusal(needs, options_.run_dir))
    return refuse_for_now(identity, request.request_id(), "start_run.scene.pile_count", *full);
  RunSetup setup = new_setup(start);
  setup.config = config;
  setup.scene = scenefile::to_proto(config);
  setup.needs = needs;
  const RunPaths making = run_paths(options_.run_dir, setup.id + kMakingSuffix);
  if (auto why = write_run_folder(making, setup, request, nullptr))
    return refuse_for_now(identity, request.request_id(), "", *why);
  admit(identity, request, std::move(setup), making.dir);
}

void Dispatcher::on_made() {
  for (MadeRun& made : maker_->take_made()) {
    const MakeJob& job = made.job;
    if (made.refused) {
      refuse(job.identity, job.request.request_id(), made.refused->first, made.refused->second);
      continue;
    }
    if (auto refusal =
            over_limits(job.setup.config.scene.pile_count, job.setup.config.processes, job.setup.needs)) {
      std::error_code ignored;
      std::filesystem::remove_all(made.making_dir, ignored);
      refuse(job.identity, job.request.request_id(), refusal->first, refusal->second);
      continue;
    }
    admit(job.identity, job.request, std::move(made.job.setup), made.making_dir);
  }
}

void Dispatcher::admit(const std::string& identity, const v1::Request& request, RunSetup setup,
                       const std::string& making_dir) {
  // Renamed into place only once made complete and admitted: a crash or a
  // full disk never leaves a half-made run (resume_runs removes the
  // leftovers), and a run that is listed has its scene and its StartRun.
  const std::string final_dir = setup.paths.dir;
  bool renamed = false;
  try {
    std::filesystem::rename(making_dir, final_dir);
    renamed = true;
    sync_directory(options_.run_dir);
    setup.log = std::make_unique<eventlog::EventLogWriter>(setup.paths.events);
  } catch (const std::exception& e) {
    // Refused: nothing of it may stay, or a restart would start it.
    std::error_code ignored;
    std::filesystem::remove_all(renamed ? final_dir : making_dir, ignored);
    log_error("{}: cannot create the run: {}", setup.id, e.what());
    return refuse_for_now(identity, request.request_id(), "",
                          std::string("cannot create the run: ") + e.what());
  }
  const std::string id = setup.id;
  const RunNeeds needs = setup.needs;
  const v1::RunOrigin origin = setup.origin;
  const bool from_state = request.start_run().origin_case() != v1::StartRun::ORIGIN_NOT_SET;
  const std::int64_t particles = setup.config.scene.pile_count;
  Run& added = registry_.add(std::make_unique<Run>(std::move(setup), links_));
  if (from_state)
    log_info("{}: accepted (N = {}), from {} {} at step {}", id, particles,
             origin.run_id().empty() ? "file" : origin.run_id(), origin.file(), origin.step());
  else
    log_info("{}: accepted (N = {})", id, particles);
  log_info("{}: estimated to need {}; a checkpoint {}", id, needs.breakdown(),
           format_bytes(needs.checkpoint_bytes));
  v1::Reply reply;
  reply.set_request_id(request.request_id());
  reply.set_ok(true);
  reply.set_effective_step(added.info().step());
  start_waiting_runs();
  *reply.add_runs() = added.info();
  clients_.reply(identity, reply);
}

void Dispatcher::refuse(const std::string& identity, std::uint64_t request_id, const std::string& field,
                        const std::string& reason) {
  refuse_with(identity, request_id, field, reason, false);
}

void Dispatcher::refuse_for_now(const std::string& identity, std::uint64_t request_id,
                                const std::string& field, const std::string& reason) {
  refuse_with(identity, request_id, field, reason, true);
}

void Dispatcher::refuse_with(const std::string& identity, std::uint64_t request_id, const std::string& field,
                             const std::string& reason, bool transient) {
  // The reason may quote the client's own strings (a run id, a file name):
  // escaped and cut in the reply, as in the log.
  const std::string safe_field = printable(field, kMaxEchoed), safe_reason = printable(reason, kMaxEchoed);
  refusals_.refused(fmt::format("refused request {}: {}{}", request_id,
                                safe_field.empty() ? "" : safe_field + ": ", safe_reason));
  v1::Reply reply;
  reply.set_request_id(request_id);
  reply.set_ok(false);
  reply.mutable_error()->set_field(safe_field);
  reply.mutable_error()->set_reason(safe_reason);
  reply.mutable_error()->set_transient(transient);
  clients_.reply(identity, reply);
}

void Dispatcher::stop_making() {
  for (const MakeJob& job : maker_->stop())
    refuse(job.identity, job.request.request_id(), "", "not started: the server is shutting down");
  for (const MadeRun& made : maker_->take_made()) {
    std::error_code ignored;
    if (!made.making_dir.empty()) std::filesystem::remove_all(made.making_dir, ignored);
    refuse(made.job.identity, made.job.request.request_id(), "", "not started: the server is shutting down");
  }
}

void Dispatcher::request_shutdown_of_runs() {
  log_info("shutting down: checkpointing {} run(s)", registry_.size());
  registry_.request_shutdown();
}

void Dispatcher::join_runs() { registry_.join(); }

void Dispatcher::answer_shutdown() {
  for (auto& [identity, reply] : shutdown_replies_) clients_.reply(identity, reply);
  shutdown_replies_.clear();
}

}  // namespace chute::server
