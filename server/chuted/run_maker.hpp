#pragma once
// Making a run's folder from a StartRun: the scene, the saved state it
// starts from (origin.h5) and the event log's StartRun, all written under
// <id>.making, to be renamed into place once the run is admitted, so that a
// crash or a full disk never leaves a half-made run.
//
// A run from a saved state (a fork, a checkpoint file, a LAMMPS data file)
// is made in a thread of its own (RunMaker): reading and writing a state
// of millions of particles takes seconds, and the I/O thread answers
// Status meanwhile. It is told by the RunLinks' made signal when one is made.
#include <condition_variable>
#include <deque>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "chute/simulation.hpp"
#include "chuted/links.hpp"
#include "chuted/run_state.hpp"

namespace chute::server {

// Writes the folder `making` of `setup` (its scene, its StartRun `request`
// completed with the scene, and `state` as origin.h5 when given). When a
// write fails, removes the folder, logs, and returns why ("cannot create
// the run: ...").
std::optional<std::string> write_run_folder(const RunPaths& making, const RunSetup& setup,
                                            const v1::Request& request, const SimulationState* state);

struct MakeJob {
  std::string identity;
  v1::Request request;
  scenefile::RunConfig requested;  // the StartRun's scene, converted
  RunSetup setup;                  // id, paths, what the StartRun says; the rest filled when made
};

struct MadeRun {
  MakeJob job;  // with its setup complete (config, scene, origin, needs)
  std::string making_dir;
  // Why it was not made (field, reason); nothing of it was kept.
  std::optional<std::pair<std::string, std::string>> refused;
};

class RunMaker {
 public:
  // `links` outlive the maker.
  RunMaker(RunLinks& links, std::string run_dir);
  ~RunMaker();
  RunMaker(const RunMaker&) = delete;
  RunMaker& operator=(const RunMaker&) = delete;

  void submit(MakeJob job);
  // The runs made (or refused) since the last call, in the order finished.
  std::vector<MadeRun> take_made();
  // Finishes the job at hand and stops; returns the jobs never begun.
  std::vector<MakeJob> stop();

 private:
  void main();
  MadeRun make(MakeJob job) const;

  RunLinks& links_;
  std::string run_dir_;
  std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<MakeJob> jobs_;
  std::vector<MadeRun> made_;
  bool stopping_ = false;
  std::thread thread_;
};

}  // namespace chute::server
