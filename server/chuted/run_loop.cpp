#include "chuted/run_loop.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <map>
#include <optional>

#include "chute/errors.hpp"
#include "chute/scene.hpp"
#include "chute_io/checkpoint.hpp"
#include "chute_io/snapshot.hpp"
#include "chute_scenejson/scene_json.hpp"
#include "chuted/log.hpp"
#include "chuted/rank_job.hpp"
#include "chuted/run_control.hpp"
#include "chuted/run_engine.hpp"
#include "chuted/run_measurements.hpp"
#include "chuted/run_replay.hpp"
#include "chuted/stream_convert.hpp"

namespace chute::server {

namespace {

struct ShutdownDuringPreparation {};
// A Stop that came while the run was being prepared: the preparation ends there.
struct StopDuringPreparation {
  QueuedCommand stop;
};

std::int64_t wall_time_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

// The step a command applies at: its at_step or at_time, or `now`.
std::int64_t target_step(const v1::Request& request, std::int64_t now, double time_step) {
  if (request.has_at_step()) return request.at_step();
  if (request.has_at_time()) return std::llround(request.at_time() / time_step);
  return now;
}

struct Refusal {
  std::string field, reason;
};

// Why a command for `target` cannot be taken when the run is at `earliest`.
std::optional<Refusal> refusal(const v1::Request& request, const RunCommand& command, std::int64_t target,
                               std::int64_t earliest, const std::string& where) {
  if (target < earliest)
    return Refusal{request.has_at_step() ? "at_step" : "at_time",
                   "step " + std::to_string(target) + " is past: " + where};
  if (command.kind == RunCommand::Kind::hold && command.hold_step && *command.hold_step < target)
    return Refusal{"hold.step", "step " + std::to_string(*command.hold_step) +
                                    " is before the step the hold applies at (" + std::to_string(target) +
                                    ")"};
  return std::nullopt;
}

}  // namespace

v1::EventRecord record_of(const v1::Request& request, std::int64_t step) {
  v1::EventRecord record;
  *record.mutable_command() = request;
  record.set_step(step);
  record.set_wall_time_unix_ns(wall_time_ns());
  return record;
}

// Everything the run's thread owns: the simulation, the measurements, the
// control state, and the commands logged for later steps.
class RunLoop {
 public:
  RunLoop(RunSetup& setup, RunShared& shared, RunOutput& output)
      : setup_(setup),
        shared_(shared),
        output_(output),
        control_(setup_.config.scene.tilt_deg, setup_.config.scene.engine.time_step, setup_.run_time,
                 setup_.origin.step(), setup_.hold_at_start) {}

  // True when the run's MPI job was lost (a rank killed): the run is to
  // resume from its checkpoint and its event log, on a new job.
  bool run() {
    try {
      prepare();
      loop();
    } catch (const RankJobLost& e) {
      warn(std::string(e.what()) + "; it resumes from its last checkpoint and its event log on a new job");
      return true;
    } catch (const ShutdownDuringPreparation&) {
      log_info("{}: shut down while preparing (a restart rebuilds it from its seed)", setup_.id);
    } catch (const StopDuringPreparation& s) {
      stop_while_preparing(s.stop);
    } catch (const std::exception& e) {
      fail(e.what());
    }
    return false;
  }

  // Ends the run as failed, for `reason`, without preparing it.
  void give_up(const std::string& reason) { fail(reason); }

 private:
  void prepare() {
    // Between chunks of the preparation (pouring, settling a large pile
    // takes minutes): a shutdown or a Stop ends it; every other command is
    // logged and answered now, and applies when the run starts.
    const auto progress = [this](const std::string&, double) {
      if (shared_.shutdown.load()) throw ShutdownDuringPreparation{};
      take_commands_while_preparing();
    };
    const eventlog::EventLog& logged = setup_.log->recovered();
    const bool from_checkpoint = setup_.resume && exists(setup_.paths.checkpoint);
    std::optional<Simulation> sim;
    if (from_checkpoint) {
      chute_io::CheckpointContents c = chute_io::read_checkpoint(setup_.paths.checkpoint);
      sim.emplace(Simulation::restore(std::move(c.state)));
      log_info("{}: resuming from the checkpoint at step {}", setup_.id, sim->step_count());
    } else if (exists(setup_.paths.origin)) {
      // A run from a saved state, with this run's engine parameters and tilt.
      chute_io::CheckpointContents c = chute_io::read_checkpoint(setup_.paths.origin);
      c.state.parameters = setup_.config.scene.engine;
      c.state.tilt_deg = setup_.config.scene.tilt_deg;
      sim.emplace(Simulation::restore(std::move(c.state)));
      if (setup_.resume) log_info("{}: no checkpoint, starting again from its origin state", setup_.id);
    } else {
      if (setup_.resume) log_info("{}: no checkpoint, rebuilding the scene from its seed", setup_.id);
      sim.emplace(build_scene(setup_.config.scene, progress));
    }
    engine_ = start_engine(std::move(*sim));
    const ReplayPlan plan =
        plan_replay(logged.records, setup_.logged_while_queued,
                    from_checkpoint ? std::optional(engine_->step_count()) : std::nullopt);
    for (const ReplayedRecord& r : plan.in_state)
      control_apply(r.record.step(), command_of(r.record.command()), r.wait_resolved);
    for (const ReplayedRecord& r : plan.to_apply)
      pending_.emplace(r.record.step(), Pending{r.record, command_of(r.record.command()), r.wait_resolved});
    measurements_.emplace(setup_.config, *engine_);
    open_snapshots();
    shared_.phase = control_.paused() ? v1::RUN_PHASE_PAUSED : v1::RUN_PHASE_RUNNING;
    report_progress();
    publish_status(v1::RunStatus::STARTED);
    if (control_.paused()) publish_status(v1::RunStatus::PAUSED);
  }

  // The engine in this process, or, for a run on several MPI processes, a
  // job of ranks started from the prepared state (the same bits).
  std::unique_ptr<RunEngine> start_engine(Simulation sim) {
    const std::int64_t processes = setup_.config.processes;
    if (processes <= 1) return std::make_unique<LocalEngine>(std::move(sim));
    auto job = std::make_unique<RankJob>(setup_.launcher, static_cast<int>(processes), sim.state(),
                                         setup_.paths.ranks_start, setup_.paths.ranks_output,
                                         [this] { return shared_.shutdown.load(); });
    log_info("{}: shared among {} MPI ranks as {} domains, {} thread(s) each (mpirun pid {}, output in {})",
             setup_.id, job->ranks(), job->domains(), setup_.launcher.threads, job->launcher_pid(),
             setup_.paths.ranks_output);
    return job;
  }

  void loop() {
    using namespace std::chrono_literals;
    for (;;) {
      const std::int64_t step = engine_->step_count();
      std::vector<std::pair<std::string, v1::Reply>> checkpoint_replies;
      bool checkpoint = apply_due(step);
      checkpoint = take_commands(step, checkpoint_replies) || checkpoint;
      // After this step's commands, as a replay sorts it (by step, then log order).
      hold_if_flow_state(step);
      // After every command of this step, so that the checkpoint holds them all.
      if (checkpoint) {
        // A checkpoint that could not be written is refused to whoever asked;
        // the run goes on (its previous checkpoint stays valid).
        std::string why = try_checkpoint("", "the asked checkpoint");
        if (why.empty()) why = try_checkpoint(setup_.paths.kept_checkpoint(step), "the kept checkpoint");
        for (auto& [identity, reply] : checkpoint_replies) {
          if (!why.empty()) {
            reply.set_ok(false);
            reply.mutable_error()->set_reason(why);
          }
          send_reply(identity, reply);
        }
      }
      if (control_.stopped()) {
        end(v1::RUN_PHASE_STOPPED, v1::RunStatus::STOPPED, "stopped by a Stop command");
        return;
      }
      if (control_.reached_end(step)) {
        end(v1::RUN_PHASE_FINISHED, v1::RunStatus::FINISHED, "reached its run_time");
        return;
      }
      if (shared_.shutdown.load()) {
        if (try_checkpoint("", "the shutdown checkpoint").empty())
          log_info("{}: checkpointed at step {} for shutdown", setup_.id, step);
        else
          log_error("{}: a restart resumes it from its previous checkpoint and its event log", setup_.id);
        return;
      }
      if (control_.paused() || control_.held(step) || io_paused_) {
        std::unique_lock lock(shared_.mutex);
        shared_.wake.wait_for(lock, 100ms, [&] { return !shared_.queue.empty() || shared_.shutdown.load(); });
        continue;
      }
      engine_->set_tilt_deg(control_.tilt_for_step(step));
      engine_->step();
      measure();
    }
  }

  // The scheduled (or replayed) commands of this step, in the order logged.
  // True if one of them is a checkpoint.
  bool apply_due(std::int64_t step) {
    bool checkpoint = false;
    while (!pending_.empty() && pending_.begin()->first <= step) {
      Pending p = std::move(pending_.begin()->second);
      pending_.erase(pending_.begin());
      apply(p.record, p.command, p.wait_resolved);
      checkpoint = checkpoint || p.command.kind == RunCommand::Kind::checkpoint;
    }
    return checkpoint;
  }

  void take_commands_while_preparing() {
    std::deque<QueuedCommand> batch;
    {
      std::lock_guard lock(shared_.mutex);
      batch.swap(shared_.queue);
    }
    while (!batch.empty()) {
      QueuedCommand c = std::move(batch.front());
      batch.pop_front();
      const RunCommand command = command_of(c.request);
      // A Stop for now (not one scheduled for a later step) ends the preparation.
      const bool stop_now = command.kind == RunCommand::Kind::stop &&
                            target_step(c.request, setup_.first_step(),
                                        setup_.config.scene.engine.time_step) <= setup_.first_step();
      if (stop_now) {
        std::lock_guard lock(shared_.mutex);  // the rest wait for the stopped run to refuse them
        shared_.queue.insert(shared_.queue.begin(), std::make_move_iterator(batch.begin()),
                             std::make_move_iterator(batch.end()));
        throw StopDuringPreparation{std::move(c)};
      }
      send_reply(c.identity, log_command_while_queued(setup_, shared_, c.request, command));
    }
  }

  // Logged at the first step, like a Stop to a queued run, so that a
  // restart lists the run as stopped instead of preparing it again.
  void stop_while_preparing(const QueuedCommand& stop) {
    const std::int64_t step = setup_.first_step();
    v1::Reply reply;
    reply.set_request_id(stop.request.request_id());
    try {
      const v1::EventRecord record = record_of(stop.request, step);
      setup_.log->append(record);
      setup_.logged.add(record);
      write_file_atomic(setup_.paths.finished, ended_marker(v1::RUN_PHASE_STOPPED, step,
                                                            "stopped by a Stop command while preparing"));
    } catch (const std::exception& e) {
      reply.set_ok(false);
      reply.mutable_error()->set_reason(std::string("could not log the stop: ") + e.what());
      send_reply(stop.identity, reply);
      return fail(std::string("a Stop while preparing could not be logged: ") + e.what());
    }
    shared_.phase = v1::RUN_PHASE_STOPPED;
    reply.set_ok(true);
    reply.set_effective_step(step);
    send_reply(stop.identity, reply);
    publish_status(v1::RunStatus::STOPPED);
    log_info("{}: stopped by a Stop command while preparing, at step {}", setup_.id, step);
    reject_queued("has ended: stopped by a Stop command while preparing");
  }

  // Logs and acknowledges the queued commands; those for this step are
  // applied at once, later ones wait in pending_. True if a checkpoint is
  // asked for now (its reply waits in checkpoint_replies until it is written).
  bool take_commands(std::int64_t step, std::vector<std::pair<std::string, v1::Reply>>& checkpoint_replies) {
    std::deque<QueuedCommand> batch;
    {
      std::lock_guard lock(shared_.mutex);
      batch.swap(shared_.queue);
    }
    bool checkpoint_asked = false;
    for (auto& c : batch) {
      v1::Reply reply;
      reply.set_request_id(c.request.request_id());
      const RunCommand command = command_of(c.request);
      const std::int64_t target =
          target_step(c.request, setup_.now(step), setup_.config.scene.engine.time_step);
      if (const auto logged = setup_.logged.logged_step(c.request)) {
        // A copy of a logged request: answered as the first was, not applied again.
        reply.set_ok(true);
        reply.set_effective_step(*logged);
        send_reply(c.identity, reply);
        continue;
      }
      if (auto why = refusal(c.request, command, target, step,
                             "the run is at step " + std::to_string(step) +
                                 " (t = " + format_number(engine_->time()) + " tau)")) {
        reply.set_ok(false);
        reply.mutable_error()->set_field(why->field);
        reply.mutable_error()->set_reason(why->reason);
        send_reply(c.identity, reply);
        continue;
      }
      v1::EventRecord record = record_of(c.request, target);
      try {
        // The writer closes itself after a failed append (its file cut back
        // to the last whole record); a paused run opens it again to try.
        if (io_paused_) setup_.log = std::make_unique<eventlog::EventLogWriter>(setup_.paths.events);
        setup_.log->append(record);
      } catch (const std::exception& e) {
        reply.set_ok(false);
        reply.mutable_error()->set_reason(std::string("could not log the command: ") + e.what());
        reply.mutable_error()->set_transient(true);
        send_reply(c.identity, reply);
        pause_for_io(e.what());
        continue;
      }
      setup_.logged.add(record);
      if (io_paused_) resume_after_io();
      reply.set_ok(true);
      reply.set_effective_step(target);
      if (target > step) {
        pending_.emplace(target, Pending{std::move(record), command, false});
        send_reply(c.identity, reply);
        continue;
      }
      apply(record, command, false);
      if (command.kind == RunCommand::Kind::checkpoint) {
        checkpoint_asked = true;
        checkpoint_replies.emplace_back(c.identity, reply);
      } else {
        send_reply(c.identity, reply);
      }
    }
    return checkpoint_asked;
  }

  // The control state's part of applying `command` (logged at `step`);
  // `wait_resolved`: a Hold waiting for a flow state whose outcome the log
  // already holds.
  void control_apply(std::int64_t step, const RunCommand& command, bool wait_resolved) {
    control_.apply(command, step);
    if (command.kind == RunCommand::Kind::hold) wait_resolved_ = wait_resolved;
    shared_.hold_step = control_.hold_step();
    shared_.hold_until = control_.hold_until();
    shared_.hold_reached = control_.hold_reached();
  }

  // `command`: the record's, converted once where the record was made or read.
  void apply(const v1::EventRecord& record, const RunCommand& command, bool wait_resolved) {
    const bool was_paused = control_.paused();
    control_apply(record.step(), command, wait_resolved);
    v1::StreamMessage m = header();
    *m.mutable_applied_command() = record;
    send_stream(m);
    if (control_.paused() != was_paused) {
      shared_.phase = control_.paused() ? v1::RUN_PHASE_PAUSED : v1::RUN_PHASE_RUNNING;
      publish_status(control_.paused() ? v1::RunStatus::PAUSED : v1::RunStatus::RESUMED);
    }
    report_progress();
  }

  // A Hold waiting for a flow state that the run is in: hold here, and log
  // the step as a Hold of the server's own, so that a replay holds here too.
  void hold_if_flow_state(std::int64_t step) {
    const v1::FlowState wanted = control_.hold_until();
    if (wanted == v1::FLOW_STATE_UNSPECIFIED || wait_resolved_ || shared_.flow_state.load() != wanted) return;
    v1::Request hold;
    hold.mutable_hold()->set_run_id(setup_.id);
    hold.mutable_hold()->set_step(step);
    hold.mutable_hold()->set_reached_flow_state(wanted);
    const v1::EventRecord record = record_of(hold, step);
    try {
      setup_.log->append(record);
    } catch (const std::exception& e) {
      log_error("{}: could not log the hold at step {} (a restart may hold elsewhere): {}", setup_.id, step,
                e.what());
    }
    apply(record, command_of(hold), false);
    log_info("{}: {} at step {}: held", setup_.id, v1::FlowState_Name(wanted), step);
  }

  void measure() {
    const std::int64_t step = engine_->step_count();
    report_progress();
    StepMeasures measured = measurements_->after_step(*engine_);
    if (measured.profile) {
      v1::StreamMessage m = header();
      m.mutable_profile()->Swap(&*measured.profile);  // a frame may be large: not copied
      send_stream(m);
    }
    if (measured.trace) {
      v1::StreamMessage m = header();
      m.mutable_trace()->Swap(&*measured.trace);
      send_stream(m);
    }
    if (measured.flow) {
      shared_.flow_window_tau = measured.flow->window_tau;
      shared_.flow_trend_window_tau = measured.flow->trend_window_tau;
      if (measured.flow->state != shared_.flow_state.load()) {
        shared_.flow_state = measured.flow->state;
        publish_status(v1::RunStatus::FLOW_STATE);
      }
    }
    if (setup_.config.checkpoint_interval > 0 && step % setup_.config.checkpoint_interval == 0)
      (void)try_checkpoint("", "the periodic checkpoint", /*retried=*/true);
    if (snapshots_ && step % setup_.config.snapshot_interval == 0) write_snapshot();
  }

  // The series starts with the first step's particles. A snapshot that
  // cannot be written ends the series (logged), never the run.
  void open_snapshots() {
    if (setup_.config.snapshot_interval <= 0) return;
    const std::string stem = setup_.paths.snapshots(setup_.first_step());
    try {
      snapshots_.emplace(stem);
      log_info("{}: snapshots every {} steps in {}.xmf (and .h5)", setup_.id, setup_.config.snapshot_interval,
               stem);
    } catch (const std::exception& e) {
      log_error("{}: no snapshots: {}", setup_.id, e.what());
      snapshots_.reset();
      return;
    }
    write_snapshot();
  }

  void write_snapshot() {
    try {
      engine_->write_snapshot(*snapshots_);
    } catch (const RankJobLost&) {
      throw;
    } catch (const std::exception& e) {
      log_error("{}: snapshots end at step {}: {}", setup_.id, engine_->step_count(), e.what());
      snapshots_.reset();
    }
  }

  void write_checkpoint(const std::string& path = "") {
    chute_io::CheckpointInfo info;
    info.scene_description = scenefile::to_json(setup_.scene);
    info.scene_seed = setup_.config.scene.seed;
    engine_->write_checkpoint(path.empty() ? setup_.paths.checkpoint : path, info);
  }

  // Writes the checkpoint (the run's, or `path`); on failure warns, keeps
  // the run going and returns why (the previous checkpoint stays valid:
  // chute_io writes a new one beside it and renames it over only when whole).
  // `retried`: the next checkpoint interval tries again (said in the warning).
  std::string try_checkpoint(const std::string& path, const std::string& what, bool retried = false) {
    try {
      write_checkpoint(path);
    } catch (const RankJobLost&) {
      throw;  // not the file's fault: the job is gone
    } catch (const std::exception& e) {
      const std::string why =
          what + " at step " + std::to_string(engine_->step_count()) + " could not be written: " + e.what();
      warn(why + (path.empty() ? "; the previous checkpoint stays valid" : "") +
           (retried ? ", and the next interval tries again" : ""));
      return why;
    }
    if (path.empty()) clear_warning();
    return "";
  }

  // The event log cannot be written: nothing more can be acknowledged, so
  // the run stops integrating until a command can be logged again (a Resume,
  // once there is space). The pause itself is not a command and is not
  // logged: a restart resumes from the last checkpoint and the log.
  void pause_for_io(const std::string& why) {
    if (io_paused_) return;
    io_paused_ = true;
    shared_.phase = v1::RUN_PHASE_PAUSED;
    warn("the event log cannot be written (" + why +
         "); the run is paused until a command can be logged: send Resume when there is space");
  }

  void resume_after_io() {
    io_paused_ = false;
    shared_.phase = control_.paused() ? v1::RUN_PHASE_PAUSED : v1::RUN_PHASE_RUNNING;
    clear_warning();
    log_info("{}: the event log is written again; the run goes on", setup_.id);
  }

  void warn(const std::string& why) {
    log_warn("{}: {}", setup_.id, why);
    {
      std::lock_guard lock(shared_.mutex);
      shared_.warning = why;
    }
    v1::StreamMessage m = header();
    m.mutable_status()->set_event(v1::RunStatus::WARNING);
    set_flow(m.mutable_status());
    m.mutable_status()->set_reason(why);
    send_stream(m);
  }

  void clear_warning() {
    {
      std::lock_guard lock(shared_.mutex);
      if (shared_.warning.empty()) return;
      shared_.warning.clear();
    }
    log_info("{}: the I/O warning is cleared", setup_.id);
    publish_status(v1::RunStatus::CLEARED);
  }

  // A run is marked ended only once its final state and its marker are on
  // disk. Until they can be written it waits (retrying every 5 s, warned
  // once); a shutdown meanwhile leaves it unmarked, so a restart resumes it
  // from its last checkpoint and ends it again, with the same bits.
  void end(v1::RunPhase phase, v1::RunStatus::Event event, const std::string& reason) {
    for (bool warned = false;;) {
      try {
        write_checkpoint(setup_.paths.final_state);
        write_file_atomic(setup_.paths.finished, ended_marker(phase, engine_->step_count(), reason));
        break;
      } catch (const RankJobLost&) {
        throw;
      } catch (const std::exception& e) {
        if (!warned)
          warn("it " + reason + " at step " + std::to_string(engine_->step_count()) +
               " but its final state could not be written (" + e.what() +
               "); it is not marked ended, and tries again every 5 s");
        warned = true;
      }
      std::unique_lock lock(shared_.mutex);
      if (shared_.wake.wait_for(lock, std::chrono::seconds(5), [&] { return shared_.shutdown.load(); })) {
        log_error("{}: shut down before its final state could be written; a restart ends it again",
                  setup_.id);
        return;
      }
    }
    clear_warning();
    shared_.phase = phase;
    publish_status(event);
    log_info("{}: {} at step {}", setup_.id, reason, engine_->step_count());
    reject_queued("has ended: " + reason);
  }

  void fail(const std::string& reason) {
    log_error("{}: failed: {}", setup_.id, reason);
    {
      std::lock_guard lock(shared_.mutex);
      shared_.failure = reason;
    }
    shared_.phase = v1::RUN_PHASE_FAILED;
    try {
      write_file_atomic(setup_.paths.finished,
                        ended_marker(v1::RUN_PHASE_FAILED, shared_.step.load(), reason));
    } catch (const std::exception& e) {
      log_error("{}: {}", setup_.id, e.what());
    }
    v1::StreamMessage m = header();
    m.mutable_status()->set_event(v1::RunStatus::FAILED);
    set_flow(m.mutable_status());
    m.mutable_status()->set_reason(reason);
    send_stream(m);
    reject_queued("has failed: " + reason);
  }

  // Commands still queued when the run ends get an answer.
  void reject_queued(const std::string& reason) {
    std::deque<QueuedCommand> batch;
    {
      std::lock_guard lock(shared_.mutex);
      batch.swap(shared_.queue);
    }
    for (auto& c : batch) {
      v1::Reply reply;
      reply.set_request_id(c.request.request_id());
      reply.set_ok(false);
      reply.mutable_error()->set_field("run_id");
      reply.mutable_error()->set_reason(setup_.id + " " + reason);
      send_reply(c.identity, reply);
    }
  }

  v1::StreamMessage header() const {
    v1::StreamMessage m;
    auto* h = m.mutable_header();
    h->set_run_id(setup_.id);
    h->set_step(engine_ ? engine_->step_count() : 0);
    h->set_time(engine_ ? engine_->time() : 0.0);
    return m;
  }

  // The flow state and the windows it was judged over, as every status event carries them.
  void set_flow(v1::RunStatus* status) const {
    status->set_flow_state(static_cast<v1::FlowState>(shared_.flow_state.load()));
    status->set_flow_window_tau(shared_.flow_window_tau.load());
    status->set_flow_trend_window_tau(shared_.flow_trend_window_tau.load());
  }

  void publish_status(v1::RunStatus::Event event) {
    v1::StreamMessage m = header();
    m.mutable_status()->set_event(event);
    set_flow(m.mutable_status());
    send_stream(m);
  }

  // What Status reports of the run's progress: its step, and the tilt its
  // next step integrates with. The control state owns the tilt (a step
  // change or a ramp); the simulation is given it step by step; this is
  // the one place its reported copy is written.
  void report_progress() {
    shared_.step = engine_->step_count();
    shared_.tilt = control_.tilt_for_step(engine_->step_count());
  }

  void send_stream(v1::StreamMessage& m) { output_.stream(m); }
  void send_reply(const std::string& identity, const v1::Reply& reply) { output_.reply(identity, reply); }

  RunSetup& setup_;
  RunShared& shared_;
  RunOutput& output_;
  RunControl control_;
  std::unique_ptr<RunEngine> engine_;
  std::optional<RunMeasurements> measurements_;
  std::optional<chute_io::SnapshotSeries> snapshots_;
  struct Pending {
    v1::EventRecord record;
    RunCommand command;  // the record's, converted once
    bool wait_resolved = false;
  };
  // Logged commands for later steps, by step; a multimap keeps the log's
  // order within a step.
  std::multimap<std::int64_t, Pending> pending_;
  bool wait_resolved_ = false;
  bool io_paused_ = false;  // the event log could not be written (pause_for_io)
};

v1::Reply log_while_queued(RunSetup& setup, RunShared& shared, const v1::Request& request) {
  return log_command_while_queued(setup, shared, request, command_of(request));
}

v1::Reply log_command_while_queued(RunSetup& setup, RunShared& shared, const v1::Request& request,
                                   const RunCommand& command) {
  v1::Reply reply;
  reply.set_request_id(request.request_id());
  const std::int64_t first = setup.first_step();
  const std::int64_t target = target_step(request, setup.now(first), setup.config.scene.engine.time_step);
  const auto refuse = [&](const std::string& field, const std::string& reason) {
    reply.set_ok(false);
    reply.mutable_error()->set_field(field);
    reply.mutable_error()->set_reason(reason);
    return reply;
  };
  if (const auto logged = setup.logged.logged_step(request)) {
    reply.set_ok(true);
    reply.set_effective_step(*logged);
    return reply;
  }
  if (auto why = refusal(request, command, target, first,
                         "the queued run goes on from step " + std::to_string(first)))
    return refuse(why->field, why->reason);
  const v1::EventRecord record = record_of(request, target);
  try {
    setup.log->append(record);
  } catch (const std::exception& e) {
    refuse("", std::string("could not log the command: ") + e.what());
    reply.mutable_error()->set_transient(true);
    return reply;
  }
  setup.logged.add(record);
  setup.logged_while_queued.push_back(record);
  if (command.kind == RunCommand::Kind::hold) {
    shared.hold_step = command.hold_step.value_or(-1);
    shared.hold_until = command.hold_until;
    shared.hold_reached = v1::FLOW_STATE_UNSPECIFIED;
  }
  reply.set_ok(true);
  reply.set_effective_step(target);
  return reply;
}

void run_loop(RunSetup& setup, RunShared& shared, RunOutput& output) {
  // A lost MPI job (run on) resumes as a restarted server would resume the
  // run: from its checkpoint, with its event log read again. Three losses
  // in a row from the same checkpoint end the run as failed.
  std::int64_t lost_from = -2;
  for (int losses = 0;;) {
    if (!RunLoop(setup, shared, output).run() || shared.shutdown.load()) return;
    try {
      setup.log.reset();  // its lock released before it is opened again
      resume_from_log(setup, std::make_unique<eventlog::EventLogWriter>(setup.paths.events));
    } catch (const std::exception& e) {
      RunLoop(setup, shared, output)
          .give_up(std::string("its MPI job was lost, and its log or checkpoint cannot be read again: ") +
                   e.what());
      return;
    }
    // The live flow state starts afresh, as after a restart of the server.
    shared.flow_state = v1::FLOW_STATE_UNSPECIFIED;
    shared.flow_window_tau = 0.0;
    shared.flow_trend_window_tau = 0.0;
    losses = setup.checkpoint_step == lost_from ? losses + 1 : 1;
    lost_from = setup.checkpoint_step;
    if (losses >= 3) {
      RunLoop(setup, shared, output)
          .give_up("its MPI job was lost 3 times in a row from the checkpoint at step " +
                   std::to_string(lost_from));
      return;
    }
    log_info("{}: a new MPI job from the checkpoint at step {}", setup.id, setup.checkpoint_step);
  }
}

}  // namespace chute::server
