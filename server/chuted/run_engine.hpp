#pragma once
// What a run's loop drives: the engine in chuted's own process
// (LocalEngine), or a job of MPI ranks that shares the run among them
// (RankJob, rank_job.hpp), with the same bits. The loop and the
// measurements see only this.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <utility>

#include "chute/depth_profile.hpp"
#include "chute/pile_summary.hpp"
#include "chute/simulation.hpp"
#include "chute_io/checkpoint.hpp"
#include "chute_io/snapshot.hpp"

namespace chute::server {

// What a step gave: a profile frame when it completed a window, a
// summary when it was a trace step.
struct EngineMeasures {
  std::optional<ProfileFrame> frame;
  std::optional<PileSummary> summary;
};

class RunEngine {
 public:
  virtual ~RunEngine() = default;
  virtual std::int64_t step_count() const = 0;
  virtual double time() const = 0;
  // The tilt the next step integrates with, and the one the last step did
  // until then (Simulation::set_tilt_deg).
  virtual double tilt_deg() const = 0;
  virtual void set_tilt_deg(double tilt_deg) = 0;
  virtual void step() = 0;
  // From now on (the run's first step), measure after each step the profile
  // sample that `profile.every` makes due (the bins from the pile's height
  // now) and the summary that `trace_interval` does. InputError for a
  // profile whose bins cannot be made.
  virtual void start_measuring(const ProfileSpec& profile, std::int64_t trace_interval) = 0;
  // What the last step measured (each once).
  virtual EngineMeasures measured() = 0;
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
  void step() override { sim_.step(); }
  void start_measuring(const ProfileSpec& profile, std::int64_t trace_interval) override {
    profiler_.emplace(profile, sim_);
    trace_interval_ = trace_interval;
  }
  EngineMeasures measured() override {
    EngineMeasures m;
    const std::int64_t step = sim_.step_count();
    if (profiler_ && profiler_->due(step)) {
      profiler_->sample(sim_);
      if (profiler_->frame_ready()) m.frame = profiler_->take_frame();
    }
    if (trace_interval_ > 0 && step % trace_interval_ == 0) m.summary = summarize(sim_);
    return m;
  }
  void write_checkpoint(const std::string& path, const chute_io::CheckpointInfo& info) override {
    chute_io::write_checkpoint(path, sim_.state(), info);
  }
  void write_snapshot(chute_io::SnapshotSeries& series) override { series.write(sim_); }

 private:
  Simulation sim_;
  std::optional<DepthProfiler> profiler_;
  std::int64_t trace_interval_ = 0;
};

}  // namespace chute::server
