#pragma once
// The server's settings, from the command line and a config file.
#include <string>
#include <vector>

namespace chute::server {

struct ServerOptions {
  std::string commands = "tcp://127.0.0.1:5555";
  std::string stream = "tcp://127.0.0.1:5556";
  std::string run_dir = "runs";
  int threads = 1;  // OpenMP threads per run
  // Runs integrated at once; more are queued (RUN_PHASE_QUEUED) in the order
  // accepted. 0: the machine's cores divided by `threads`, at least 1.
  int max_runs = 0;
  // Admission limits, so that one request cannot take the machine: the
  // largest request frame read (before it is parsed), the particles of one
  // run, and the particles of every run not ended (running or queued).
  long long max_request_bytes = 1 << 20;
  long long max_particles = 5'000'000;
  long long max_total_particles = 10'000'000;
  // The memory one run, and every run not ended, may be estimated to need
  // before it is accepted (admission.hpp), in bytes; 0: half and three
  // quarters of the machine's physical memory.
  long long max_run_memory = 0;
  long long max_total_memory = 0;
  // Authentication (server/README.md): the server's CURVE key pair file,
  // the allow-list of client public keys, and the keys that may shut the
  // server down (empty: every allowed key). Binding beyond loopback needs
  // them, unless insecure_no_auth says otherwise (logged as a warning).
  std::string curve_key, curve_allow, admin_keys;
  bool insecure_no_auth = false;
  // Runs on MPI processes (Scene.processes > 1, server/README.md): the
  // launcher, its extra arguments (split at spaces: a hostfile,
  // --oversubscribe), chute-ranks (empty: beside chuted), and the address
  // chuted binds each run's link to (loopback unless rank 0 may run on
  // another host).
  std::string mpirun = "mpirun";
  std::string mpirun_args;
  std::string ranks_program;
  std::string rank_link_address = "127.0.0.1";
};

// A config file: `key = value` lines (# comments) or a flat JSON object,
// with the keys commands, stream, run-dir (or run_dir), threads, max-runs,
// max-request-bytes, max-particles, max-total-particles, max-run-memory,
// max-total-memory (sizes: 4GB, 512MiB, or bytes), curve-key,
// curve-allow, admin-keys, insecure-no-auth (true or false), mpirun,
// mpirun-args, ranks-program, rank-link-address. Sets the
// options it names in `options`, except those listed in `keep` (given on
// the command line). Throws std::runtime_error naming the file and key.
void apply_config_file(const std::string& path, ServerOptions& options, const std::vector<std::string>& keep);

}  // namespace chute::server
