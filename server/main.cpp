// chuted: hosts engine runs behind ZeroMQ (server/README.md).
#include <CLI/CLI.hpp>
#include <atomic>
#include <csignal>

#include "chute_files/hdf5_handles.hpp"
#include "chuted/log.hpp"
#include "chuted/options.hpp"
#include "chuted/server.hpp"

namespace {
std::atomic<bool> g_stop{false};
extern "C" void on_signal(int) { g_stop = true; }
}  // namespace

int main(int argc, char** argv) {
  using namespace chute::server;
  ServerOptions options;
  std::string config_file;
  CLI::App app{"chuted: runs granular chute simulations behind ZeroMQ (commands on ROUTER, stream on XPUB)."};
  auto* commands =
      app.add_option("--commands", options.commands, "command endpoint (ROUTER)")->capture_default_str();
  auto* stream = app.add_option("--stream", options.stream, "stream endpoint (XPUB)")->capture_default_str();
  auto* run_dir = app.add_option("--run-dir", options.run_dir, "folder of the runs")->capture_default_str();
  auto* threads = app.add_option("--threads", options.threads, "engine (OpenMP) threads per run")
                      ->check(CLI::PositiveNumber)
                      ->capture_default_str();
  auto* max_runs = app.add_option("--max-runs", options.max_runs,
                                  "runs integrated at once, the rest queued in order (0: cores / threads)")
                       ->check(CLI::NonNegativeNumber)
                       ->capture_default_str();
  auto* max_request = app.add_option("--max-request-bytes", options.max_request_bytes,
                                     "largest request frame read; a larger one is refused unparsed")
                          ->check(CLI::PositiveNumber)
                          ->capture_default_str();
  auto* max_particles =
      app.add_option("--max-particles", options.max_particles, "particles of one run, at most")
          ->check(CLI::PositiveNumber)
          ->capture_default_str();
  auto* max_total = app.add_option("--max-total-particles", options.max_total_particles,
                                   "particles of every run not ended (running or queued), at most")
                        ->check(CLI::PositiveNumber)
                        ->capture_default_str();
  auto* max_run_memory =
      app.add_option("--max-run-memory", options.max_run_memory,
                     "memory one run may be estimated to need (4GB, 512MiB; 0: half the machine's)")
          ->transform(CLI::AsSizeValue(true))
          ->capture_default_str();
  auto* max_total_memory =
      app.add_option(
             "--max-total-memory", options.max_total_memory,
             "memory every run not ended may be estimated to need (0: three quarters of the machine's)")
          ->transform(CLI::AsSizeValue(true))
          ->capture_default_str();
  auto* curve_key =
      app.add_option("--curve-key", options.curve_key,
                     "the server's CURVE key pair file (chutectl keygen): authenticate clients");
  auto* curve_allow = app.add_option("--curve-allow", options.curve_allow,
                                     "the client public keys admitted, one per line (with --curve-key)");
  auto* admin_keys =
      app.add_option("--admin-keys", options.admin_keys,
                     "the client public keys that may shut the server down (default: all admitted)");
  auto* insecure = app.add_flag("--insecure-no-auth", options.insecure_no_auth,
                                "bind beyond loopback without authentication (logged as a warning)");
  auto* mpirun = app.add_option("--mpirun", options.mpirun, "the MPI launcher of runs on several processes")
                     ->capture_default_str();
  auto* mpirun_args = app.add_option("--mpirun-args", options.mpirun_args,
                                     "its extra arguments, split at spaces (a hostfile, --oversubscribe)");
  auto* ranks_program =
      app.add_option("--ranks-program", options.ranks_program, "chute-ranks (default: beside chuted)");
  auto* link_address = app.add_option("--rank-link-address", options.rank_link_address,
                                      "the address a run's MPI job reaches chuted at")
                           ->capture_default_str();
  app.add_option("--config", config_file,
                 "key = value or JSON file with the same keys; the command line wins");
  app.set_version_flag("--version", std::string("chuted ") + CHUTE_VERSION);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;  // a bad command line: 2
  }
  try {
    if (!config_file.empty()) {
      std::vector<std::string> keep;
      if (commands->count()) keep.push_back("commands");
      if (stream->count()) keep.push_back("stream");
      if (run_dir->count()) keep.push_back("run-dir");
      if (threads->count()) keep.push_back("threads");
      if (max_runs->count()) keep.push_back("max-runs");
      if (max_request->count()) keep.push_back("max-request-bytes");
      if (max_particles->count()) keep.push_back("max-particles");
      if (max_total->count()) keep.push_back("max-total-particles");
      if (max_run_memory->count()) keep.push_back("max-run-memory");
      if (max_total_memory->count()) keep.push_back("max-total-memory");
      if (curve_key->count()) keep.push_back("curve-key");
      if (curve_allow->count()) keep.push_back("curve-allow");
      if (admin_keys->count()) keep.push_back("admin-keys");
      if (insecure->count()) keep.push_back("insecure-no-auth");
      if (mpirun->count()) keep.push_back("mpirun");
      if (mpirun_args->count()) keep.push_back("mpirun-args");
      if (ranks_program->count()) keep.push_back("ranks-program");
      if (link_address->count()) keep.push_back("rank-link-address");
      apply_config_file(config_file, options, keep);
    }
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    // A file-size limit (ulimit -f) makes a write fail with EFBIG, which the
    // runs survive like a full disk, instead of killing the server.
    std::signal(SIGXFSZ, SIG_IGN);
    // A checkpoint that failed on a full disk must not make the exit fail
    // inside HDF5's own teardown (see skip_library_teardown).
    chute_files::h5::skip_library_teardown();
    Server server(options);
    server.serve(g_stop);
  } catch (const std::exception& e) {
    log_error("{}", e.what());
    return 1;
  }
  log_info("stopped");
  return 0;
}
