#include "chuted/run_maker.hpp"

#include <filesystem>

#include "chute_io/checkpoint.hpp"
#include "chute_scenefile/scene_file.hpp"
#include "chute_scenejson/scene_json.hpp"
#include "chuted/log.hpp"
#include "chuted/run_loop.hpp"
#include "chuted/run_origin.hpp"

namespace chute::server {

namespace {

void write_folder(const RunPaths& making, const RunSetup& setup, const v1::Request& request,
                  const SimulationState* state) {
  std::filesystem::remove_all(making.dir);
  std::filesystem::create_directories(making.dir);
  write_file_atomic(making.scene, scenefile::to_json(setup.scene));
  if (state) {
    chute_io::CheckpointInfo info;
    info.scene_description = scenefile::to_json(setup.scene);
    info.scene_seed = setup.config.scene.seed;
    chute_io::write_checkpoint(making.origin, *state, info);
  }
  eventlog::EventLogWriter log(making.events);
  v1::EventRecord record = record_of(request, setup.origin.step());
  *record.mutable_command()->mutable_start_run()->mutable_scene() = setup.scene;  // complete
  if (state) *record.mutable_origin() = setup.origin;
  log.append(record);
}

}  // namespace

std::optional<std::string> write_run_folder(const RunPaths& making, const RunSetup& setup,
                                            const v1::Request& request, const SimulationState* state) {
  try {
    write_folder(making, setup, request, state);
    return std::nullopt;
  } catch (const std::exception& e) {
    std::error_code ignored;
    std::filesystem::remove_all(making.dir, ignored);
    log_error("{}: cannot create the run: {}", setup.id, e.what());
    return std::string("cannot create the run: ") + e.what();
  }
}

RunMaker::RunMaker(RunLinks& links, std::string run_dir) : links_(links), run_dir_(std::move(run_dir)) {
  thread_ = std::thread([this] { main(); });
}

RunMaker::~RunMaker() { (void)stop(); }

void RunMaker::submit(MakeJob job) {
  {
    std::lock_guard lock(mutex_);
    jobs_.push_back(std::move(job));
  }
  wake_.notify_all();
}

std::vector<MadeRun> RunMaker::take_made() {
  std::lock_guard lock(mutex_);
  return std::exchange(made_, {});
}

std::vector<MakeJob> RunMaker::stop() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
  std::lock_guard lock(mutex_);
  return {std::make_move_iterator(jobs_.begin()), std::make_move_iterator(jobs_.end())};
}

void RunMaker::main() {
  // Made in this thread, used only here: says that take_made() has more.
  const std::function<void()> signal_made = links_.made_signal();
  for (;;) {
    MakeJob job;
    {
      std::unique_lock lock(mutex_);
      wake_.wait(lock, [&] { return stopping_ || !jobs_.empty(); });
      if (stopping_) return;
      job = std::move(jobs_.front());
      jobs_.pop_front();
    }
    MadeRun made = make(std::move(job));
    {
      std::lock_guard lock(mutex_);
      made_.push_back(std::move(made));
    }
    signal_made();
  }
}

MadeRun RunMaker::make(MakeJob job) const {
  MadeRun made{std::move(job), "", std::nullopt};
  RunSetup& setup = made.job.setup;
  StartingState from;
  try {
    from = starting_state(run_dir_, made.job.request.start_run(), made.job.requested);
  } catch (const OriginError& e) {
    made.refused = {e.field, e.reason};
    return made;
  }
  setup.config = from.config;
  setup.scene = scenefile::to_proto(from.config);
  setup.origin = from.origin;
  setup.needs = estimate_needs(from.config, static_cast<std::int64_t>(from.state.particles.fixed_count));
  if (auto full = disk_refusal(setup.needs, run_dir_)) {
    made.refused = {"start_run.scene.pile_count", *full};
    return made;
  }
  const RunPaths making = run_paths(run_dir_, setup.id + kMakingSuffix);
  if (auto why = write_run_folder(making, setup, made.job.request, &from.state)) {
    made.refused = {"", *why};
    return made;
  }
  made.making_dir = making.dir;
  return made;
}

}  // namespace chute::server
