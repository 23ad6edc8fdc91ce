#include "chuted/server.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <filesystem>
#include <limits>
#include <optional>
#include <thread>
#include <vector>
#include <zmq_addon.hpp>

#include "chute_files/key_file.hpp"
#include "chute_io/checkpoint.hpp"
#include "chute_scenefile/scene_file.hpp"
#include "chute_scenejson/scene_json.hpp"
#include "chuted/admission.hpp"
#include "chuted/log.hpp"
#include "chuted/request_check.hpp"
#include "chuted/request_head.hpp"
#include "chuted/run_loop.hpp"
#include "chuted/run_maker.hpp"
#include "chuted/run_origin.hpp"

namespace chute::server {

namespace {

std::string bind_socket(zmq::socket_t& socket, const std::string& endpoint) {
  socket.bind(endpoint);
  return socket.get(zmq::sockopt::last_endpoint);
}

std::string as_string(const zmq::message_t& m) {
  return std::string(static_cast<const char*>(m.data()), m.size());
}

}  // namespace

Server::Server(ServerOptions options)
    : options_(std::move(options)),
      context_(1),
      router_(context_, zmq::socket_type::router),
      xpub_(context_, zmq::socket_type::xpub),
      pull_(context_, zmq::socket_type::pull) {
  static std::atomic<int> instances{0};
  inproc_ = "inproc://chuted-runs-" + std::to_string(++instances);
  pull_.set(zmq::sockopt::rcvhwm, 100000);
  pull_.bind(inproc_);
  secure_sockets();
  router_.set(zmq::sockopt::linger, 1000);
  commands_endpoint_ = bind_socket(router_, options_.commands);
  xpub_.set(zmq::sockopt::sndhwm, 1000);  // a slow subscriber loses messages; nothing waits for it
  xpub_.set(zmq::sockopt::xpub_welcome_msg, kStreamWelcome);  // to every new connection (stream.proto)
  xpub_.set(zmq::sockopt::linger, 0);
  stream_endpoint_ = bind_socket(xpub_, options_.stream);
  std::filesystem::create_directories(options_.run_dir);
  next_run_ = next_run_number(options_.run_dir);
  maker_ = std::make_unique<RunMaker>(context_, inproc_, options_.run_dir);
  const std::int64_t machine = physical_memory_bytes();
  const long long unlimited = std::numeric_limits<long long>::max();
  if (options_.max_run_memory == 0) options_.max_run_memory = machine > 0 ? machine / 2 : unlimited;
  if (options_.max_total_memory == 0) options_.max_total_memory = machine > 0 ? machine / 4 * 3 : unlimited;
  log_info("limits: {} particles per run, {} in all; {} per run, {} in all (estimated before a run is built)",
           options_.max_particles, options_.max_total_particles, format_bytes(options_.max_run_memory),
           format_bytes(options_.max_total_memory));
  log_info("commands on {}, stream on {}, runs in {}, {} thread(s) per run, {} run(s) at once",
           commands_endpoint_, stream_endpoint_, options_.run_dir, options_.threads, max_runs());
  resume_runs();
}

Server::~Server() { shut_down_runs(); }

void Server::resume_runs() {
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
      setup.log = std::move(log);
      setup.resume = true;
      if (exists(paths.checkpoint)) setup.checkpoint_step = chute_io::read_checkpoint_step(paths.checkpoint);
      runs_[id] = std::make_unique<Run>(std::move(setup), context_, inproc_, instance_);
      waiting_.push_back(id);  // in the order they were accepted
      log_info("{}: resuming", id);
    } catch (const std::exception& e) {
      log_error("{}: cannot resume: {}", id, e.what());
    }
  }
  start_waiting_runs();
}

RunSetup Server::setup_from_disk(const std::string& id, const RunPaths& paths,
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
  setup.needs = estimate_needs(setup.config);
  return setup;
}

void Server::list_ended_run(const std::string& id, const RunPaths& paths) {
  try {
    auto run = std::make_unique<Run>(setup_from_disk(id, paths, eventlog::read_event_log(paths.events)),
                                     context_, inproc_, instance_);
    run->mark_ended(parse_ended_marker(read_file(paths.finished)));
    runs_[id] = std::move(run);
  } catch (const std::exception& e) {
    log_warn("{}: ended, but cannot be listed: {}", id, e.what());
  }
}

void Server::serve(const std::atomic<bool>& stop) {
  using namespace std::chrono_literals;
  while (!shutdown_asked_ && !stop.load()) {
    std::vector<zmq::pollitem_t> items = {{router_.handle(), 0, ZMQ_POLLIN, 0},
                                          {xpub_.handle(), 0, ZMQ_POLLIN, 0},
                                          {pull_.handle(), 0, ZMQ_POLLIN, 0}};
    try {
      zmq::poll(items, 100ms);
    } catch (const zmq::error_t& e) {
      if (e.num() == EINTR) continue;
      throw;
    }
    if (items[2].revents & ZMQ_POLLIN) on_internal();
    if (items[0].revents & ZMQ_POLLIN) on_command();
    if (items[1].revents & ZMQ_POLLIN) on_subscription();
    if (!waiting_.empty()) start_waiting_runs();
  }
  // StartRuns from a saved state still being made are not started.
  for (const MakeJob& job : maker_->stop())
    send_error(job.identity, job.request.request_id(), "", "not started: the server is shutting down");
  for (const MadeRun& made : maker_->take_made()) {
    std::error_code ignored;
    if (!made.making_dir.empty()) std::filesystem::remove_all(made.making_dir, ignored);
    send_error(made.job.identity, made.job.request.request_id(), "",
               "not started: the server is shutting down");
  }
  log_info("shutting down: checkpointing {} run(s)", runs_.size());
  shut_down_runs();
  for (auto& [identity, reply] : shutdown_replies_) send_reply(identity, reply);
  shutdown_replies_.clear();
}

void Server::shut_down_runs() {
  for (auto& [id, run] : runs_) run->request_shutdown();
  // Keep forwarding what the runs push while they finish, so none blocks on a full queue.
  for (;;) {
    bool all = true;
    for (auto& [id, run] : runs_) all = all && (run->exited() || !run->started());
    while (true) {
      zmq::pollitem_t item{pull_.handle(), 0, ZMQ_POLLIN, 0};
      zmq::poll(&item, 1, std::chrono::milliseconds(all ? 0 : 20));
      if (!(item.revents & ZMQ_POLLIN)) break;
      on_internal();
    }
    if (all) break;
  }
  for (auto& [id, run] : runs_) run->join();
}

void Server::on_command() {
  std::vector<zmq::message_t> frames;
  if (!zmq::recv_multipart(router_, std::back_inserter(frames), zmq::recv_flags::dontwait)) return;
  if (frames.empty()) return;
  const std::string identity = as_string(frames[0]);
  if (frames.size() != 3 || frames[1].size() != 0) {
    send_error(identity, 0, "frames",
               "expected an empty delimiter frame and one chute.v1.Request frame, got " +
                   std::to_string(frames.size() - 1) + " frame(s)");
    return;
  }
  // A frame that cannot be read in full is refused naming the request_id
  // that its head holds, where it holds one, so that the client can match it.
  const auto head_id = [&] { return request_id_of(frames[2].data(), frames[2].size()).value_or(0); };
  if (static_cast<long long>(frames[2].size()) > options_.max_request_bytes) {
    send_error(identity, head_id(), "request",
               fmt::format("{} bytes, more than max-request-bytes ({}): not read", frames[2].size(),
                           options_.max_request_bytes));
    return;
  }
  v1::Request request;
  if (!request.ParseFromArray(frames[2].data(), static_cast<int>(frames[2].size()))) {
    send_error(identity, head_id(), "request", "the payload does not parse as a chute.v1.Request");
    return;
  }
  // Set by the ZAP handler (curve_auth.cpp) for an admitted CURVE client.
  const char* user = zmq_msg_gets(frames[2].handle(), "User-Id");
  handle(identity, request, user ? user : "");
}

void Server::secure_sockets() {
  const bool beyond = !is_loopback(options_.commands) || !is_loopback(options_.stream);
  const std::string outside = !is_loopback(options_.commands) ? options_.commands : options_.stream;
  if (options_.curve_key.empty()) {
    if (!options_.curve_allow.empty() || !options_.admin_keys.empty())
      throw std::runtime_error("--curve-allow and --admin-keys need --curve-key (the server's key pair)");
    if (beyond && !options_.insecure_no_auth)
      throw std::runtime_error(outside +
                               " is beyond loopback: give --curve-key and --curve-allow (server/README.md, "
                               "Authentication), or --insecure-no-auth to serve it to anyone who reaches it");
    if (beyond)
      log_warn("--insecure-no-auth: {} and {} take commands from anyone who reaches them, Shutdown included",
               options_.commands, options_.stream);
    return;
  }
  if (options_.curve_allow.empty())
    throw std::runtime_error("--curve-key needs --curve-allow (the client public keys to admit)");
  if (!zmq_has("curve")) throw std::runtime_error("--curve-key: this libzmq was built without CURVE");
  const chute_files::CurveKeyPair keys = chute_files::read_key_file(options_.curve_key);
  if (keys.secret_key.empty())
    throw std::runtime_error(options_.curve_key + ": holds no secret key (give the key pair, not its .pub)");
  std::set<std::string> admitted;
  for (const auto& key : chute_files::read_public_keys(options_.curve_allow)) admitted.insert(key);
  if (!options_.admin_keys.empty())
    for (const auto& key : chute_files::read_public_keys(options_.admin_keys)) admins_.insert(key);
  admitted.insert(admins_.begin(), admins_.end());
  authenticator_ = std::make_unique<ZapAuthenticator>(context_, admitted);
  const std::array<std::uint8_t, 32> secret = chute_files::key_bytes(keys.secret_key);
  for (zmq::socket_t* socket : {&router_, &xpub_}) {
    socket->set(zmq::sockopt::curve_server, 1);
    socket->set(zmq::sockopt::curve_secretkey, zmq::const_buffer(secret.data(), secret.size()));
    socket->set(zmq::sockopt::zap_domain, "chute");
  }
  log_info("CURVE on both sockets (server key {}): {} client key(s) admitted, {}", keys.public_key,
           admitted.size(),
           admins_.empty() ? std::string("each may shut the server down")
                           : fmt::format("{} of them may shut the server down", admins_.size()));
}

void Server::handle(const std::string& identity, const v1::Request& request, const std::string& user) {
  scenefile::RunConfig config;
  if (auto error = check_request(request, &config)) {
    send_error(identity, request.request_id(), error->field, error->reason);
    return;
  }
  switch (request.command_case()) {
    case v1::Request::kStartRun:
      return start_run(identity, request, std::move(config));
    case v1::Request::kShutdown: {
      if (!admins_.empty() && !admins_.count(user))
        return send_error(identity, request.request_id(), "shutdown",
                          "needs an administrator key (--admin-keys); this client's is " +
                              (user.empty() ? std::string("none") : user));
      v1::Reply reply;
      reply.set_request_id(request.request_id());
      reply.set_ok(true);
      shutdown_replies_.emplace_back(identity, reply);
      shutdown_asked_ = true;
      return;
    }
    case v1::Request::kStatus: {
      v1::Reply reply;
      reply.set_request_id(request.request_id());
      const std::string id = target_run_id(request);
      if (!id.empty() && !runs_.count(id))
        return send_error(identity, request.request_id(), "status.run_id",
                          "no run " + id + " on this server");
      for (const auto& [rid, run] : runs_)
        if (id.empty() || rid == id) *reply.add_runs() = run->info();
      if (request.status().latest() && !id.empty()) {
        // Subscriptions that came before this request take effect first, so
        // that nothing published after this reply misses their subscriber.
        on_subscription();
        for (const auto& [topic, bytes] : cache_.latest_matching(stream_topic(id, "")))
          reply.add_latest_messages(bytes);
      }
      reply.set_ok(true);
      return send_reply(identity, reply);
    }
    default:
      break;
  }
  const std::string field = command_name(request) + ".run_id";
  const std::string id = target_run_id(request);
  const auto it = runs_.find(id);
  if (it == runs_.end())
    return send_error(identity, request.request_id(), field, "no run " + id + " on this server");
  if (it->second->ended() || it->second->exited())
    return send_error(identity, request.request_id(), field, id + " has ended");
  if (!it->second->started() && request.command_case() == v1::Request::kStop && !request.has_at_step() &&
      !request.has_at_time()) {
    // A queued run ends without ever starting; other commands wait in its queue.
    try {
      it->second->stop_queued(request);
    } catch (const std::exception& e) {
      return send_error(identity, request.request_id(), field,
                        std::string("could not stop the queued run: ") + e.what());
    }
    log_info("{}: stopped while queued", id);
    start_waiting_runs();
    v1::Reply reply;
    reply.set_request_id(request.request_id());
    reply.set_ok(true);
    reply.set_effective_step(it->second->info().step());
    return send_reply(identity, reply);
  }
  if (!it->second->started()) return send_reply(identity, it->second->log_while_queued(request));
  it->second->submit({identity, request});
}

std::optional<std::string> Server::over_particle_limits(std::int64_t particles) const {
  if (particles > options_.max_particles)
    return fmt::format("{} particles, more than max-particles ({}) of this server", particles,
                       options_.max_particles);
  std::int64_t others = 0;
  for (const auto& [id, run] : runs_)
    if (!run->ended()) others += run->pile_count();
  if (others + particles > options_.max_total_particles)
    return fmt::format(
        "{} particles, with the {} of the runs not ended more than max-total-particles ({}) of this "
        "server",
        particles, others, options_.max_total_particles);
  return std::nullopt;
}

std::optional<std::pair<std::string, std::string>> Server::over_limits(std::int64_t particles,
                                                                       const RunNeeds& needs) const {
  if (auto refusal = over_particle_limits(particles))
    return std::pair{std::string("start_run.scene.pile_count"), *refusal};
  const std::int64_t bytes = needs.memory_bytes();
  if (bytes > options_.max_run_memory)
    return std::pair{needs.dominant_field(),
                     fmt::format("the run would need about {}; more than max-run-memory ({}) of this server",
                                 needs.breakdown(), format_bytes(options_.max_run_memory))};
  std::int64_t others = 0;
  for (const auto& [id, run] : runs_)
    if (!run->ended()) others += run->needs().memory_bytes();
  if (others + bytes > options_.max_total_memory)
    return std::pair{
        needs.dominant_field(),
        fmt::format("the run would need about {}; with the {} of the runs not ended more than "
                    "max-total-memory ({}) of this server",
                    needs.breakdown(), format_bytes(others), format_bytes(options_.max_total_memory))};
  return std::nullopt;
}

RunSetup Server::new_setup(const v1::StartRun& start) {
  RunSetup setup;
  setup.id = run_id_for(next_run_++);
  setup.paths = run_paths(options_.run_dir, setup.id);
  if (start.has_run_time()) setup.run_time = start.run_time();
  setup.hold_at_start = start.hold_at_start();
  setup.label = start.label();
  setup.omp_threads = options_.threads;
  return setup;
}

void Server::start_run(const std::string& identity, const v1::Request& request, scenefile::RunConfig config) {
  const v1::StartRun& start = request.start_run();
  if (start.origin_case() != v1::StartRun::ORIGIN_NOT_SET) {
    // Reading and writing the saved state may take seconds: made by the
    // RunMaker, admitted and answered in on_made().
    maker_->submit({identity, request, std::move(config), new_setup(start)});
    return;
  }
  const RunNeeds needs = estimate_needs(config);
  if (auto refusal = over_limits(config.scene.pile_count, needs))
    return send_error(identity, request.request_id(), refusal->first, refusal->second);
  if (auto full = disk_refusal(needs, options_.run_dir))
    return send_error(identity, request.request_id(), "start_run.scene.pile_count", *full);
  RunSetup setup = new_setup(start);
  setup.config = config;
  setup.scene = scenefile::to_proto(config);
  setup.needs = needs;
  const RunPaths making = run_paths(options_.run_dir, setup.id + kMakingSuffix);
  if (auto why = write_run_folder(making, setup, request, nullptr))
    return send_error(identity, request.request_id(), "", *why);
  admit(identity, request, std::move(setup), making.dir);
}

void Server::on_made() {
  for (MadeRun& made : maker_->take_made()) {
    const MakeJob& job = made.job;
    if (made.refused) {
      send_error(job.identity, job.request.request_id(), made.refused->first, made.refused->second);
      continue;
    }
    if (auto refusal = over_limits(job.setup.config.scene.pile_count, job.setup.needs)) {
      std::error_code ignored;
      std::filesystem::remove_all(made.making_dir, ignored);
      send_error(job.identity, job.request.request_id(), refusal->first, refusal->second);
      continue;
    }
    admit(job.identity, job.request, std::move(made.job.setup), made.making_dir);
  }
}

void Server::admit(const std::string& identity, const v1::Request& request, RunSetup setup,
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
    return send_error(identity, request.request_id(), "", std::string("cannot create the run: ") + e.what());
  }
  const std::string id = setup.id;
  const RunNeeds needs = setup.needs;
  const v1::RunOrigin origin = setup.origin;
  const bool from_state = request.start_run().origin_case() != v1::StartRun::ORIGIN_NOT_SET;
  const std::int64_t particles = setup.config.scene.pile_count;
  auto run = std::make_unique<Run>(std::move(setup), context_, inproc_, instance_);
  Run& added = *run;
  runs_[id] = std::move(run);
  waiting_.push_back(id);
  v1::Reply reply;
  reply.set_request_id(request.request_id());
  reply.set_ok(true);
  reply.set_effective_step(added.info().step());
  if (from_state)
    log_info("{}: accepted (N = {}), from {} {} at step {}", id, particles,
             origin.run_id().empty() ? "file" : origin.run_id(), origin.file(), origin.step());
  else
    log_info("{}: accepted (N = {})", id, particles);
  log_info("{}: estimated to need {}; a checkpoint {}", id, needs.breakdown(),
           format_bytes(needs.checkpoint_bytes));
  start_waiting_runs();
  *reply.add_runs() = added.info();
  send_reply(identity, reply);
}

int Server::max_runs() const {
  if (options_.max_runs > 0) return options_.max_runs;
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  return std::max(1, static_cast<int>(cores) / std::max(1, options_.threads));
}

void Server::start_waiting_runs() {
  int active = 0;
  for (const auto& [id, run] : runs_)
    if (run->started() && !run->exited()) ++active;
  while (!waiting_.empty() && active < max_runs()) {
    const std::string id = waiting_.front();
    waiting_.pop_front();
    Run& run = *runs_.at(id);
    if (run.ended()) continue;  // stopped while queued
    run.set_queue_position(0);
    run.start();
    ++active;
    log_info("{}: started", id);
  }
  std::int64_t position = 0;
  for (const auto& id : waiting_) {
    Run& run = *runs_.at(id);
    if (run.ended()) continue;
    const bool newly = run.queue_position() == 0;
    run.set_queue_position(++position);
    if (newly) log_info("{}: queued (position {}; {} run(s) at once)", id, position, max_runs());
  }
}

void Server::on_subscription() {
  // Read and dropped: a subscriber joins through the welcome and Status
  // {latest} (stream.proto), so no subscription makes the server send
  // anything, and no subscriber's behaviour reaches another's stream.
  zmq::message_t m;
  while (xpub_.recv(m, zmq::recv_flags::dontwait)) {
  }
}

void Server::on_internal() {
  for (int i = 0; i < 1000; ++i) {
    std::vector<zmq::message_t> frames;
    if (!zmq::recv_multipart(pull_, std::back_inserter(frames), zmq::recv_flags::dontwait)) return;
    if (frames.size() == 3 && as_string(frames[0]) == "S") {
      // Numbered and serialised by the run (run_publisher.hpp): only forwarded here.
      cache_.remember(as_string(frames[1]), frames[2]);
      std::array<zmq::message_t, 2> out{std::move(frames[1]), std::move(frames[2])};
      zmq::send_multipart(xpub_, out, zmq::send_flags::dontwait);
    } else if (frames.size() == 1 && as_string(frames[0]) == "M") {
      on_made();
    } else if (frames.size() == 3 && as_string(frames[0]) == "R") {
      std::array<zmq::const_buffer, 3> out{zmq::buffer(frames[1].data(), frames[1].size()),
                                           zmq::const_buffer{},
                                           zmq::buffer(frames[2].data(), frames[2].size())};
      zmq::send_multipart(router_, out, zmq::send_flags::dontwait);
    }
  }
}

void Server::send_reply(const std::string& identity, const v1::Reply& reply) {
  const std::string bytes = reply.SerializeAsString();
  std::array<zmq::const_buffer, 3> frames{zmq::buffer(identity), zmq::const_buffer{}, zmq::buffer(bytes)};
  zmq::send_multipart(router_, frames, zmq::send_flags::dontwait);
}

void Server::send_error(const std::string& identity, std::uint64_t request_id, const std::string& field,
                        const std::string& reason) {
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
  send_reply(identity, reply);
}

}  // namespace chute::server
