#include "chuted/run.hpp"

#include <array>
#include <chrono>
#include <cmath>
#include <deque>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "chute/depth_profile.hpp"
#include "chute/errors.hpp"
#include "chute/flow_state.hpp"
#include "chute/pile_summary.hpp"
#include "chute/scene.hpp"
#include "chute_io/checkpoint.hpp"
#include "chute_scenefile/scene_json.hpp"
#include "chuted/log.hpp"
#include "chuted/run_control.hpp"
#include "chuted/stream_convert.hpp"

namespace chute::server {

namespace {

struct ShutdownDuringPreparation {};

std::int64_t wall_time_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

v1::FlowState to_proto(FlowState s) {
  switch (s) {
    case FlowState::at_rest: return v1::FLOW_STATE_AT_REST;
    case FlowState::steady: return v1::FLOW_STATE_STEADY;
    case FlowState::accelerating: return v1::FLOW_STATE_ACCELERATING;
    case FlowState::decelerating: return v1::FLOW_STATE_DECELERATING;
    case FlowState::avalanching: return v1::FLOW_STATE_AVALANCHING;
    case FlowState::irregular: return v1::FLOW_STATE_IRREGULAR;
  }
  return v1::FLOW_STATE_UNSPECIFIED;
}

}  // namespace

// Everything the run thread owns.
class RunThread {
 public:
  explicit RunThread(Run& run)
      : run_(run),
        setup_(run.setup_),
        push_(run.context_, zmq::socket_type::push),
        control_(setup_.config.scene.tilt_deg, setup_.config.scene.engine.time_step, setup_.run_time) {
    push_.set(zmq::sockopt::sndhwm, 100000);
    push_.set(zmq::sockopt::linger, 0);
    push_.connect(run.inproc_);
  }

  void run() {
    try {
      prepare();
      loop();
    } catch (const ShutdownDuringPreparation&) {
      log_info("{}: shut down while preparing (a restart rebuilds it from its seed)", setup_.id);
    } catch (const std::exception& e) {
      fail(e.what());
    }
  }

 private:
  void prepare() {
    const auto progress = [this](const std::string&, double) {
      if (run_.shutdown_.load()) throw ShutdownDuringPreparation{};
    };
    const eventlog::EventLog& logged = setup_.log->recovered();
    std::int64_t from_step = 0;
    if (setup_.resume && exists(setup_.paths.checkpoint)) {
      chute_io::CheckpointContents c = chute_io::read_checkpoint(setup_.paths.checkpoint);
      from_step = c.state.step;
      sim_.emplace(Simulation::restore(std::move(c.state)));
      log_info("{}: resuming from the checkpoint at step {}", setup_.id, from_step);
    } else {
      if (setup_.resume) log_info("{}: no checkpoint, rebuilding the scene from its seed", setup_.id);
      sim_.emplace(build_scene(setup_.config.scene, progress));
    }
    // The log's records: those at or before the checkpoint are in the state
    // but still set the control state; later ones are replayed at their steps.
    for (const auto& record : logged.records) {
      if (record.command().command_case() == v1::Request::kStartRun) continue;
      if (record.step() <= from_step && sim_->step_count() == from_step)
        control_.apply(record.command(), record.step());
      else
        replay_.push_back(record);
    }
    profiler_.emplace(setup_.config.profile, *sim_);
    kinetic_window_ = static_cast<std::size_t>(
        std::max<std::int64_t>(3, setup_.config.profile.window / std::max<std::int64_t>(1, setup_.config.trace_interval)));
    run_.phase_ = control_.paused() ? v1::RUN_PHASE_PAUSED : v1::RUN_PHASE_RUNNING;
    publish_info();
    publish_status(v1::RunStatus::STARTED);
    if (control_.paused()) publish_status(v1::RunStatus::PAUSED);
  }

  void loop() {
    using namespace std::chrono_literals;
    for (;;) {
      const std::int64_t step = sim_->step_count();
      while (!replay_.empty() && replay_.front().step() == step) {
        apply(replay_.front(), "");
        replay_.pop_front();
      }
      take_commands(step);
      if (control_.stopped()) return end(v1::RUN_PHASE_STOPPED, v1::RunStatus::STOPPED, "stopped by a Stop command");
      if (control_.reached_end(step))
        return end(v1::RUN_PHASE_FINISHED, v1::RunStatus::FINISHED, "reached its run_time");
      if (run_.shutdown_.load()) {
        write_checkpoint();
        log_info("{}: checkpointed at step {} for shutdown", setup_.id, step);
        return;
      }
      if (control_.paused()) {
        std::unique_lock lock(run_.mutex_);
        run_.wake_.wait_for(lock, 100ms, [&] { return !run_.queue_.empty() || run_.shutdown_.load(); });
        continue;
      }
      sim_->set_tilt_deg(control_.tilt_for_step(step));
      sim_->step();
      measure();
    }
  }

  void take_commands(std::int64_t step) {
    std::deque<QueuedCommand> batch;
    {
      std::lock_guard lock(run_.mutex_);
      batch.swap(run_.queue_);
    }
    bool checkpoint_asked = false;
    std::vector<std::pair<std::string, v1::Reply>> checkpoint_replies;
    for (auto& c : batch) {
      v1::EventRecord record;
      *record.mutable_command() = c.request;
      record.set_step(step);
      record.set_wall_time_unix_ns(wall_time_ns());
      v1::Reply reply;
      reply.set_request_id(c.request.request_id());
      try {
        setup_.log->append(record);
      } catch (const std::exception& e) {
        reply.set_ok(false);
        reply.mutable_error()->set_reason(std::string("could not log the command: ") + e.what());
        send_reply(c.identity, reply);
        continue;
      }
      apply(record, c.identity);
      reply.set_ok(true);
      reply.set_effective_step(step);
      if (c.request.command_case() == v1::Request::kCheckpoint) {
        checkpoint_asked = true;
        checkpoint_replies.emplace_back(c.identity, reply);
      } else {
        send_reply(c.identity, reply);
      }
    }
    // After the whole batch, so that the checkpoint holds every command of this step.
    if (checkpoint_asked) {
      write_checkpoint();
      for (auto& [identity, reply] : checkpoint_replies) send_reply(identity, reply);
    }
  }

  void apply(const v1::EventRecord& record, const std::string&) {
    const bool was_paused = control_.paused();
    control_.apply(record.command(), record.step());
    v1::StreamMessage m = header();
    *m.mutable_applied_command() = record;
    send_stream(m);
    if (control_.paused() != was_paused) {
      run_.phase_ = control_.paused() ? v1::RUN_PHASE_PAUSED : v1::RUN_PHASE_RUNNING;
      publish_status(control_.paused() ? v1::RunStatus::PAUSED : v1::RunStatus::RESUMED);
    }
    run_.tilt_ = control_.tilt_for_step(record.step());
  }

  void measure() {
    const std::int64_t step = sim_->step_count();
    run_.step_ = step;
    run_.tilt_ = sim_->tilt_deg();
    if (profiler_->due(step)) {
      profiler_->sample(*sim_);
      if (profiler_->frame_ready()) {
        v1::StreamMessage m = header();
        to_proto(profiler_->take_frame(), m.mutable_profile());
        send_stream(m);
      }
    }
    if (step % setup_.config.trace_interval == 0) {
      const PileSummary s = summarize(*sim_);
      v1::StreamMessage m = header();
      to_proto(s, m.mutable_trace());
      send_stream(m);
      kinetic_.push_back(s.kinetic_energy_per_particle);
      if (kinetic_.size() > kinetic_window_) kinetic_.pop_front();
      if (kinetic_.size() == kinetic_window_) {
        const v1::FlowState state =
            to_proto(classify_flow(std::vector<double>(kinetic_.begin(), kinetic_.end()), setup_.config.flow));
        if (state != run_.flow_state_.load()) {
          run_.flow_state_ = state;
          publish_status(v1::RunStatus::FLOW_STATE);
        }
      }
    }
    if (setup_.config.checkpoint_interval > 0 && step % setup_.config.checkpoint_interval == 0) write_checkpoint();
  }

  void write_checkpoint(const std::string& path = "") {
    chute_io::CheckpointInfo info;
    info.scene_description = scenefile::to_json(setup_.scene);
    info.scene_seed = setup_.config.scene.seed;
    chute_io::write_checkpoint(path.empty() ? setup_.paths.checkpoint : path, sim_->state(), info);
  }

  void end(v1::RunPhase phase, v1::RunStatus::Event event, const std::string& reason) {
    write_checkpoint(setup_.paths.final_state);
    write_file_atomic(setup_.paths.finished, reason + "\n");
    run_.phase_ = phase;
    publish_status(event);
    log_info("{}: {} at step {}", setup_.id, reason, sim_->step_count());
    reject_queued("has ended: " + reason);
  }

  void fail(const std::string& reason) {
    log_error("{}: failed: {}", setup_.id, reason);
    {
      std::lock_guard lock(run_.mutex_);
      run_.failure_ = reason;
    }
    run_.phase_ = v1::RUN_PHASE_FAILED;
    try {
      write_file_atomic(setup_.paths.finished, "failed: " + reason + "\n");
    } catch (const std::exception& e) {
      log_error("{}: {}", setup_.id, e.what());
    }
    v1::StreamMessage m = header();
    m.mutable_status()->set_event(v1::RunStatus::FAILED);
    m.mutable_status()->set_flow_state(static_cast<v1::FlowState>(run_.flow_state_.load()));
    m.mutable_status()->set_reason(reason);
    send_stream(m);
    reject_queued("has failed: " + reason);
  }

  // Commands still queued when the run ends get an answer.
  void reject_queued(const std::string& reason) {
    std::deque<QueuedCommand> batch;
    {
      std::lock_guard lock(run_.mutex_);
      batch.swap(run_.queue_);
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
    h->set_step(sim_ ? sim_->step_count() : 0);
    h->set_time(sim_ ? sim_->time() : 0.0);
    return m;
  }

  void publish_status(v1::RunStatus::Event event) {
    v1::StreamMessage m = header();
    m.mutable_status()->set_event(event);
    m.mutable_status()->set_flow_state(static_cast<v1::FlowState>(run_.flow_state_.load()));
    send_stream(m);
  }

  void publish_info() {
    run_.step_ = sim_->step_count();
    run_.tilt_ = control_.tilt_for_step(sim_->step_count() - 1);
  }

  void send_stream(const v1::StreamMessage& m) {
    const std::string bytes = m.SerializeAsString();
    std::array<zmq::const_buffer, 2> frames{zmq::str_buffer("S"), zmq::buffer(bytes)};
    // Never block the run on the stream: drop when the I/O thread lags far behind.
    zmq::send_multipart(push_, frames, zmq::send_flags::dontwait);
  }

  void send_reply(const std::string& identity, const v1::Reply& reply) {
    if (identity.empty()) return;
    const std::string bytes = reply.SerializeAsString();
    std::array<zmq::const_buffer, 3> frames{zmq::str_buffer("R"), zmq::buffer(identity), zmq::buffer(bytes)};
    zmq::send_multipart(push_, frames);
  }

  Run& run_;
  RunSetup& setup_;
  zmq::socket_t push_;
  RunControl control_;
  std::optional<Simulation> sim_;
  std::optional<DepthProfiler> profiler_;
  std::deque<v1::EventRecord> replay_;
  std::deque<double> kinetic_;
  std::size_t kinetic_window_ = 3;
};

Run::Run(RunSetup setup, zmq::context_t& context, std::string inproc_endpoint)
    : setup_(std::move(setup)), context_(context), inproc_(std::move(inproc_endpoint)) {
  tilt_ = setup_.config.scene.tilt_deg;
}

Run::~Run() {
  request_shutdown();
  join();
}

void Run::start() { thread_ = std::thread([this] { main(); }); }

void Run::main() {
#ifdef _OPENMP
  omp_set_num_threads(setup_.omp_threads);
#endif
  {
    RunThread t(*this);
    t.run();
  }  // the PUSH socket closes here, in its own thread
  exited_ = true;
}

void Run::submit(QueuedCommand command) {
  {
    std::lock_guard lock(mutex_);
    queue_.push_back(std::move(command));
  }
  wake_.notify_all();
}

void Run::request_shutdown() {
  shutdown_ = true;
  wake_.notify_all();
}

bool Run::ended() const {
  const int p = phase_.load();
  return p == v1::RUN_PHASE_FINISHED || p == v1::RUN_PHASE_STOPPED || p == v1::RUN_PHASE_FAILED;
}

void Run::join() {
  if (thread_.joinable()) thread_.join();
}

v1::RunInfo Run::info() const {
  v1::RunInfo i;
  i.set_run_id(setup_.id);
  i.set_phase(static_cast<v1::RunPhase>(phase_.load()));
  i.set_step(step_.load());
  i.set_time(static_cast<double>(step_.load()) * setup_.config.scene.engine.time_step);
  i.set_tilt_deg(tilt_.load());
  i.set_flow_state(static_cast<v1::FlowState>(flow_state_.load()));
  {
    std::lock_guard lock(mutex_);
    i.set_failure_reason(failure_);
  }
  *i.mutable_scene() = setup_.scene;
  return i;
}

}  // namespace chute::server
