#pragma once
// A run shared among the ranks of an MPI job: chuted starts `mpirun -np K
// chute-ranks ...` (apps/chute_ranks.cpp) from the run's state and drives it
// over the rank link (chute_ranklink/rank_link.hpp), one request at a time,
// from the run's thread. The same bits as the run in chuted's own process
// (DomainSimulation's promise). The job's output goes to a file in the
// run's folder. mpirun is its own process group and gets SIGTERM when the
// run's thread (and so chuted) is gone; a job that ends on its own (a rank
// killed) throws RankJobLost at the next request, and the run loop resumes
// the run from its checkpoint and its event log on a new job.
#include <sys/types.h>

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "chuted/rank_launcher.hpp"
#include "chuted/run_engine.hpp"

namespace chute::server {

class RankJobLost : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class RankJob final : public RunEngine {
 public:
  // Writes `start` to `state_file`, starts the job on `processes` ranks
  // (output appended to `output_file`) and waits until every rank holds the
  // state. Throws RankJobLost when the job ends or stays silent before it
  // is ready, std::runtime_error (with the job's last output) when it
  // answers that it cannot start (a state it cannot read, a bad grid).
  // `cancelled` is asked while a reply is awaited: true (chuted shuts
  // down) ends the wait with RankJobLost, so that a stuck job (a rank
  // stopped, a host gone silent) cannot hold the run's thread.
  RankJob(const RankLauncher& launcher, int processes, const SimulationState& start,
          const std::string& state_file, const std::string& output_file, std::function<bool()> cancelled);
  ~RankJob() override;  // asks the job to end; kills it if it does not
  RankJob(const RankJob&) = delete;
  RankJob& operator=(const RankJob&) = delete;

  std::int64_t step_count() const override { return step_; }
  double time() const override { return static_cast<double>(step_) * time_step_; }
  double tilt_deg() const override { return tilt_deg_; }
  void set_tilt_deg(double tilt_deg) override { tilt_deg_ = tilt_deg; }
  void step() override;
  void start_measuring(const ProfileSpec& profile, std::int64_t trace_interval) override;
  EngineMeasures measured() override { return std::exchange(measured_, {}); }
  void write_checkpoint(const std::string& path, const chute_io::CheckpointInfo& info) override;
  void write_snapshot(chute_io::SnapshotSeries& series) override;

  // The particles and touching pairs, gathered on rank 0 and sent over.
  PileSample pile_sample();

  pid_t launcher_pid() const { return pid_; }
  int ranks() const { return ranks_; }
  std::string domains() const { return domains_; }

 private:
  // Sends a request and returns the reply's payload; a reply with an error
  // throws std::runtime_error with the job's message.
  std::string request(const std::string& message);
  // The next reply, or RankJobLost when the job ends first (or, before it
  // is ready, `deadline` passes).
  std::string receive(std::chrono::steady_clock::time_point deadline);
  bool job_ended();
  std::string last_output() const;
  void stop_job();

  std::function<bool()> cancelled_;
  struct Link;  // chuted's end of the rank link (ZeroMQ), kept out of this header
  std::unique_ptr<Link> link_;
  std::string output_file_;
  pid_t pid_ = -1;
  int exit_status_ = 0;
  bool ended_ = false;
  int ranks_ = 0;
  std::string domains_;
  std::int64_t step_ = 0;
  double time_step_ = 0.0;
  double tilt_deg_ = 0.0;
  EngineMeasures measured_;  // what the last step's reply carried
};

}  // namespace chute::server
