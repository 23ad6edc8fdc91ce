#include "chuted/run.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif

#include "chuted/run_loop.hpp"

namespace chute::server {

Run::Run(RunSetup setup, RunLinks& links) : setup_(std::move(setup)), links_(links) {
  shared_.tilt = setup_.config.scene.tilt_deg;
  shared_.step = setup_.first_step();
  if (setup_.hold_at_start) shared_.hold_step = setup_.origin.step();
}

void Run::mark_ended(const EndedMarker& marker) {
  shared_.phase = marker.phase;
  shared_.step = marker.step;
  std::lock_guard lock(shared_.mutex);
  if (marker.phase == v1::RUN_PHASE_FAILED) shared_.failure = marker.reason;
}

void Run::set_queue_position(std::int64_t position) {
  shared_.queue_position = position;
  if (position > 0)
    shared_.phase = v1::RUN_PHASE_QUEUED;
  else if (shared_.phase.load() == v1::RUN_PHASE_QUEUED)
    shared_.phase = v1::RUN_PHASE_PREPARING;
}

v1::Reply Run::log_while_queued(const v1::Request& request) {
  return server::log_while_queued(setup_, shared_, request);
}

void Run::stop_queued(const v1::Request& stop) {
  const v1::EventRecord record = record_of(stop, shared_.step.load());
  setup_.log->append(record);
  setup_.logged.add(record);
  write_file_atomic(setup_.paths.finished, ended_marker(v1::RUN_PHASE_STOPPED, shared_.step.load(),
                                                        "stopped by a Stop command before it started"));
  shared_.queue_position = 0;
  shared_.phase = v1::RUN_PHASE_STOPPED;
}

Run::~Run() {
  request_shutdown();
  join();
}

void Run::start() {
  thread_ = std::thread([this] { main(); });
}

void Run::main() {
#ifdef _OPENMP
  omp_set_num_threads(setup_.omp_threads);
#endif
  {
    const std::unique_ptr<RunOutput> output = links_.output_for(setup_.id);
    run_loop(setup_, shared_, *output);
  }  // the way out closes here, in the thread that used it
  exited_ = true;
}

void Run::submit(QueuedCommand command) {
  {
    std::lock_guard lock(shared_.mutex);
    shared_.queue.push_back(std::move(command));
  }
  shared_.wake.notify_all();
}

void Run::request_shutdown() {
  shared_.shutdown = true;
  shared_.wake.notify_all();
}

bool Run::ended() const {
  const int p = shared_.phase.load();
  return p == v1::RUN_PHASE_FINISHED || p == v1::RUN_PHASE_STOPPED || p == v1::RUN_PHASE_FAILED;
}

void Run::join() {
  if (thread_.joinable()) thread_.join();
}

v1::RunInfo Run::info() const {
  v1::RunInfo i;
  i.set_run_id(setup_.id);
  i.set_phase(static_cast<v1::RunPhase>(shared_.phase.load()));
  i.set_step(shared_.step.load());
  i.set_time(static_cast<double>(shared_.step.load()) * setup_.config.scene.engine.time_step);
  i.set_tilt_deg(shared_.tilt.load());
  i.set_flow_state(static_cast<v1::FlowState>(shared_.flow_state.load()));
  i.set_flow_window_tau(shared_.flow_window_tau.load());
  i.set_flow_trend_window_tau(shared_.flow_trend_window_tau.load());
  {
    std::lock_guard lock(shared_.mutex);
    i.set_failure_reason(shared_.failure);
    i.set_warning(shared_.warning);
  }
  *i.mutable_scene() = setup_.scene;
  if (shared_.hold_step.load() >= 0) i.set_hold_step(shared_.hold_step.load());
  const int phase = shared_.phase.load();
  i.set_held((phase == v1::RUN_PHASE_RUNNING || phase == v1::RUN_PHASE_PAUSED) &&
             shared_.hold_step.load() >= 0 && shared_.step.load() >= shared_.hold_step.load());
  i.set_hold_until_flow_state(static_cast<v1::FlowState>(shared_.hold_until.load()));
  i.set_hold_reached_flow_state(static_cast<v1::FlowState>(shared_.hold_reached.load()));
  *i.mutable_origin() = setup_.origin;
  i.set_queue_position(shared_.queue_position.load());
  i.set_label(setup_.label);
  i.set_memory_estimate_bytes(setup_.needs.memory_bytes());
  i.set_checkpoint_estimate_bytes(setup_.needs.checkpoint_bytes);
  if (setup_.run_time) i.set_run_time(*setup_.run_time);
  if (setup_.config.snapshot_interval > 0)
    i.set_snapshot_series(setup_.paths.snapshots(setup_.first_step()) + ".xmf");
  return i;
}

}  // namespace chute::server
