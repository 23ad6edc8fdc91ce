#pragma once
// How chuted starts the MPI job of a run on several processes (rank_job.hpp).
#include <chrono>
#include <string>
#include <vector>

namespace chute::server {

// How chuted starts a job: mpirun and its extra arguments (a hostfile,
// --oversubscribe; under Slurm mpirun takes the allocation's hosts itself),
// the chute-ranks program, and each rank's threads.
struct RankLauncher {
  std::string mpirun = "mpirun";
  std::vector<std::string> mpirun_args;
  std::string program;  // chute-ranks (--ranks-program, or rank_program_beside); empty: none found
  // The address chuted's end of the link binds to: loopback unless rank 0
  // may run on another host.
  std::string link_address = "127.0.0.1";
  int threads = 1;
  std::chrono::seconds start_timeout{120};
};

// chute-ranks where chuted's build or installation puts it: in chuted's
// folder, or in ../apps of a build tree. Empty when neither holds it.
std::string rank_program_beside(const std::string& chuted_executable);

}  // namespace chute::server
