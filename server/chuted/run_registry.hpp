#pragma once
// The server's runs, by id, and the queue of those waiting to start: what
// admission counts (the particles and memory of the runs not ended) and
// what Status lists. Owned by the I/O thread.
#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "chute/v1/run.pb.h"
#include "chuted/run.hpp"

namespace chute::server {

class RunRegistry {
 public:
  // `max_runs` runs integrate at once (> 0); the rest wait in the order added.
  explicit RunRegistry(int max_runs) : max_runs_(max_runs) {}

  int max_runs() const { return max_runs_; }
  // Adds a run that has not started to the end of the queue; a listed run
  // that ended before this server started is added with `queued` false.
  Run& add(std::unique_ptr<Run> run, bool queued = true);
  // The run `id`, or null.
  Run* find(const std::string& id) const;
  bool empty() const { return runs_.empty(); }
  std::size_t size() const { return runs_.size(); }
  // Status: every run, or only `id` when it is not empty, in id order.
  std::vector<v1::RunInfo> infos(const std::string& id = "") const;

  // Starts queued runs, in the order added, while fewer than max_runs()
  // run; numbers the queue's positions (logged when a run is newly queued).
  void start_waiting();
  bool any_waiting() const { return !waiting_.empty(); }

  // What the runs not ended hold, for admission.
  std::int64_t particles_not_ended() const;
  std::int64_t memory_not_ended() const;

  // Shutdown: every run checkpoints and leaves itself unfinished.
  void request_shutdown();
  bool all_exited() const;  // every started run has exited
  void join();

 private:
  int max_runs_;
  std::map<std::string, std::unique_ptr<Run>> runs_;
  std::deque<std::string> waiting_;  // queued runs, first to start first
};

}  // namespace chute::server
