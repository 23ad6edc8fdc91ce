#pragma once
// What a run's loop drives: the engine in chuted's own process
// (LocalEngine), or a job of MPI ranks that shares the run among them
// (RankJob, rank_job.hpp), with the same bits. The loop and the
// measurements see only this.
#include <cstdint>
#include <memory>
#include <string>
#include <utility>

#include "chute/pile_sample.hpp"
#include "chute/pile_summary.hpp"
#include "chute/simulation.hpp"
#include "chute_io/checkpoint.hpp"
#include "chute_io/snapshot.hpp"

namespace chute::server {

class RunEngine {
 public:
  virtual ~RunEngine() = default;
  virtual std::int64_t step_count() const = 0;
  virtual double time() const = 0;
  // The tilt the next step integrates with, and the one the last step did
  // until then (Simulation::set_tilt_deg).
  virtual double tilt_deg() const = 0;
  virtual void set_tilt_deg(double tilt_deg) = 0;
  virtual double box_area() const = 0;
  virtual void step() = 0;
  virtual PileSummary summary() = 0;
  virtual PileSample pile_sample() = 0;
  virtual void write_checkpoint(const std::string& path, const chute_io::CheckpointInfo& info) = 0;
  virtual void write_snapshot(chute_io::SnapshotSeries& series) = 0;
};

class LocalEngine final : public RunEngine {
 public:
  explicit LocalEngine(Simulation sim) : sim_(std::move(sim)) {}
  std::int64_t step_count() const override { return sim_.step_count(); }
  double time() const override { return sim_.time(); }
  double tilt_deg() const override { return sim_.tilt_deg(); }
  void set_tilt_deg(double tilt_deg) override { sim_.set_tilt_deg(tilt_deg); }
  double box_area() const override { return sim_.box().area(); }
  void step() override { sim_.step(); }
  PileSummary summary() override { return summarize(sim_); }
  PileSample pile_sample() override { return sample_pile(sim_); }
  void write_checkpoint(const std::string& path, const chute_io::CheckpointInfo& info) override {
    chute_io::write_checkpoint(path, sim_.state(), info);
  }
  void write_snapshot(chute_io::SnapshotSeries& series) override { series.write(sim_); }

 private:
  Simulation sim_;
};

}  // namespace chute::server
