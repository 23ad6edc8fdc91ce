#include "chuted/run_registry.hpp"

#include "chuted/log.hpp"

namespace chute::server {

Run& RunRegistry::add(std::unique_ptr<Run> run, bool queued) {
  Run& added = *run;
  const std::string id = run->id();
  runs_[id] = std::move(run);
  if (queued) waiting_.push_back(id);
  return added;
}

Run* RunRegistry::find(const std::string& id) const {
  const auto it = runs_.find(id);
  return it == runs_.end() ? nullptr : it->second.get();
}

std::vector<v1::RunInfo> RunRegistry::infos(const std::string& id) const {
  std::vector<v1::RunInfo> out;
  for (const auto& [rid, run] : runs_)
    if (id.empty() || rid == id) out.push_back(run->info());
  return out;
}

void RunRegistry::start_waiting() {
  // Slots: a run on K MPI processes takes K (admission refuses a run of
  // more processes than there are slots). The queue keeps its order: a run
  // that does not fit yet waits, and so do those behind it.
  std::int64_t active = 0;
  for (const auto& [id, run] : runs_)
    if (run->started() && !run->exited()) active += run->processes();
  while (!waiting_.empty()) {
    Run& run = *runs_.at(waiting_.front());
    if (run.ended()) {  // stopped while queued
      waiting_.pop_front();
      continue;
    }
    if (active > 0 && active + run.processes() > max_runs_) break;
    waiting_.pop_front();
    run.set_queue_position(0);
    run.start();
    active += run.processes();
    log_info("{}: started", run.id());
  }
  std::int64_t position = 0;
  for (const auto& id : waiting_) {
    Run& run = *runs_.at(id);
    if (run.ended()) continue;
    const bool newly = run.queue_position() == 0;
    run.set_queue_position(++position);
    if (newly) log_info("{}: queued (position {}; {} run(s) at once)", id, position, max_runs_);
  }
}

std::int64_t RunRegistry::particles_not_ended() const {
  std::int64_t total = 0;
  for (const auto& [id, run] : runs_)
    if (!run->ended()) total += run->pile_count();
  return total;
}

std::int64_t RunRegistry::memory_not_ended() const {
  std::int64_t total = 0;
  for (const auto& [id, run] : runs_)
    if (!run->ended()) total += run->needs().memory_bytes();
  return total;
}

void RunRegistry::request_shutdown() {
  for (auto& [id, run] : runs_) run->request_shutdown();
}

bool RunRegistry::all_exited() const {
  for (const auto& [id, run] : runs_)
    if (run->started() && !run->exited()) return false;
  return true;
}

void RunRegistry::join() {
  for (auto& [id, run] : runs_) run->join();
}

}  // namespace chute::server
