#pragma once
// The run directory: one folder per run, <run-dir>/<run_id>/, holding
//   scene.json     the complete scene (scenefile::to_json), written before the run starts
//   events.log     the event log (chute_eventlog)
//   checkpoint.h5  the latest checkpoint (chute_io, written atomically)
//   checkpoint-<step>.h5  one per Checkpoint command, kept (forks start from them)
//   origin.h5      for a run from a saved state: that state (as a checkpoint)
//   final.h5       the state the run ended with
//   finished       a marker: the run has ended (its one line says why); absent: resume it
#include <cstdint>
#include <string>
#include <vector>

#include "chute/v1/run.pb.h"

namespace chute::server {

struct RunPaths {
  std::string dir, scene, events, checkpoint, final_state, finished, origin;
  // A run on MPI processes: the state its job starts from, and the job's output.
  std::string ranks_start, ranks_output;
  std::string kept_checkpoint(std::int64_t step) const;  // checkpoint-<step>.h5
  // The stem of the run's snapshot series (<stem>.h5, <stem>.xmf): "snapshots"
  // for a run from step 0, "snapshots-from-<step>" for one that goes on from a
  // saved state (a resumed run keeps the series it wrote before).
  std::string snapshots(std::int64_t first_step) const;
};
RunPaths run_paths(const std::string& run_dir, const std::string& run_id);

// "run-<n>" for n >= 1; 0 for any other name.
long run_number(const std::string& run_id);
std::string run_id_for(long number);
// The run ids found in run_dir (folders named run-<n>), in increasing n.
std::vector<std::string> list_runs(const std::string& run_dir);
// 1 + the highest n found (1 for an empty or missing folder).
long next_run_number(const std::string& run_dir);

// The `finished` marker: "<phase> at step <n>: <reason>\n" (phase one of
// finished, stopped, failed). Older markers held the reason alone.
struct EndedMarker {
  v1::RunPhase phase = v1::RUN_PHASE_FINISHED;
  std::int64_t step = 0;
  std::string reason;
};
std::string ended_marker(v1::RunPhase phase, std::int64_t step, const std::string& reason);
EndedMarker parse_ended_marker(const std::string& text);

// A run being made lives in <run_id> + this until it is complete.
inline const std::string kMakingSuffix = ".making";
// fsync of a folder, so that a rename in it survives a crash.
void sync_directory(const std::string& path);

// Writes `text` to path + ".tmp", syncs it and renames it over `path`.
void write_file_atomic(const std::string& path, const std::string& text);
std::string read_file(const std::string& path);
bool exists(const std::string& path);

}  // namespace chute::server
