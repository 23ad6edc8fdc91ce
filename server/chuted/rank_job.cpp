#include "chuted/rank_job.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <thread>
#include <zmq.hpp>

#include "chute_ranklink/rank_link.hpp"

namespace chute::server {

namespace link = chute::ranklink;

struct RankJob::Link {
  zmq::context_t context{1};
  zmq::socket_t socket;
};

namespace {

std::string describe_exit(int status) {
  if (WIFEXITED(status)) return "mpirun exited with " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status)) return "mpirun was killed by signal " + std::to_string(WTERMSIG(status));
  return "mpirun ended";
}

std::string absolute(const std::string& path) { return std::filesystem::absolute(path).string(); }

}  // namespace

std::string rank_program_beside(const std::string& chuted_executable) {
  namespace fs = std::filesystem;
  const fs::path folder = fs::path(chuted_executable).parent_path();
  for (const fs::path& candidate : {folder / "chute-ranks", folder / ".." / "apps" / "chute-ranks"}) {
    std::error_code ec;
    if (fs::is_regular_file(candidate, ec)) return fs::canonical(candidate, ec).string();
  }
  return "";
}

RankJob::RankJob(const RankLauncher& launcher, int processes, const SimulationState& start,
                 const std::string& state_file, const std::string& output_file,
                 std::function<bool()> cancelled)
    : cancelled_(std::move(cancelled)),
      output_file_(absolute(output_file)),
      step_(start.step),
      time_step_(start.parameters.time_step),
      tilt_deg_(start.tilt_deg) {
  const std::string& program = launcher.program;
  if (program.empty())
    throw std::runtime_error(
        "a run on MPI processes needs chute-ranks: none beside chuted (give --ranks-program)");
  chute_io::write_checkpoint(state_file, start, {"the state a run's MPI job starts from", 0, 0});
  link_ = std::make_unique<Link>();
  link_->socket = zmq::socket_t(link_->context, zmq::socket_type::pair);
  link_->socket.set(zmq::sockopt::linger, 0);
  link_->socket.bind("tcp://" + launcher.link_address + ":*");
  const std::string endpoint = link_->socket.get(zmq::sockopt::last_endpoint);

  std::vector<std::string> args{launcher.mpirun};
  args.insert(args.end(), launcher.mpirun_args.begin(), launcher.mpirun_args.end());
  for (const std::string& a :
       {std::string("-np"), std::to_string(processes), program, std::string("--link"), endpoint,
        std::string("--state"), absolute(state_file), std::string("--threads"),
        std::to_string(launcher.threads), std::string("--watch-pid"), std::to_string(::getpid())})
    args.push_back(a);
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  {
    std::ofstream out(output_file_, std::ios::app);
    out << "--- chuted starts:";
    for (const std::string& a : args) out << ' ' << a;
    out << '\n';
  }
  const int out = ::open(output_file_.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (out < 0) throw std::runtime_error("cannot open " + output_file_ + " for the MPI job's output");
  const int in = ::open("/dev/null", O_RDONLY | O_CLOEXEC);
  const pid_t parent = ::getpid();
  pid_ = ::fork();
  if (pid_ == 0) {
    // Only async-signal-safe calls between fork and exec: chuted has threads.
    ::setpgid(0, 0);                     // its own group, so that it can be ended whole
    ::prctl(PR_SET_PDEATHSIG, SIGTERM);  // the run's thread, and so chuted, gone: end
    if (::getppid() != parent) ::_exit(127);
    ::dup2(in, 0);
    ::dup2(out, 1);
    ::dup2(out, 2);
    // Nothing else of chuted's: its other runs' open HDF5 files and sockets
    // would stay open (and locked) as long as the job lives.
    ::close_range(3, ~0U, 0);
    ::execvp(argv[0], argv.data());
    ::_exit(127);
  }
  ::close(out);
  if (in >= 0) ::close(in);
  if (pid_ < 0) throw std::runtime_error("cannot start mpirun: fork failed");
  try {
    const std::string ready = receive(std::chrono::steady_clock::now() + launcher.start_timeout);
    if (ready.empty() || static_cast<link::Status>(ready[0]) != link::Status::ok)
      throw std::runtime_error(ready.empty() ? std::string("an empty answer") : ready.substr(1));
    link::Reader r(std::string_view(ready).substr(1));
    const auto info = r.get<link::ReadyInfo>();
    r.expect_end();
    if (info.step != step_) throw std::runtime_error("the job holds another step than the run's state");
    ranks_ = info.ranks;
    domains_ = std::to_string(info.domains_x) + "x" + std::to_string(info.domains_y);
  } catch (const RankJobLost& e) {
    // It ended or went silent before it was ready: perhaps for a passing
    // reason (a host still cleaning up, a busy allocation), so tried again,
    // as a lost job is (the run loop gives up after three in a row).
    stop_job();
    throw RankJobLost(std::string("the run's MPI job did not start: ") + e.what());
  } catch (const std::exception& e) {
    stop_job();
    throw std::runtime_error(std::string("the run's MPI job did not start: ") + e.what() + last_output());
  }
}

RankJob::~RankJob() {
  if (!ended_) {
    try {
      link_->socket.send(zmq::buffer(link::message(link::Op::quit)), zmq::send_flags::dontwait);
      (void)receive(std::chrono::steady_clock::now() + std::chrono::seconds(10));
      for (int k = 0; k < 100 && !job_ended(); ++k)
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
    } catch (const std::exception&) {
    }
  }
  stop_job();
}

void RankJob::step() {
  link::StepReply reply = link::decode_step_reply(
      request(link::message(link::Op::step, link::Writer().put(link::StepRequest{tilt_deg_}).take())));
  step_ = reply.step;
  measured_ = {std::move(reply.frame), std::move(reply.summary)};
}

void RankJob::start_measuring(const ProfileSpec& profile, std::int64_t trace_interval) {
  (void)request(
      link::message(link::Op::measure_start, link::encode(link::MeasureStart{profile, trace_interval})));
}

PileSample RankJob::pile_sample() { return link::decode_sample(request(link::message(link::Op::sample))); }

void RankJob::write_checkpoint(const std::string& path, const chute_io::CheckpointInfo& info) {
  (void)request(link::message(
      link::Op::checkpoint,
      link::encode(link::CheckpointRequest{absolute(path), info.scene_description, info.scene_seed})));
}

void RankJob::write_snapshot(chute_io::SnapshotSeries& series) {
  const PileSample sample = pile_sample();
  series.write(sample.particles, sample.step, sample.time);
}

std::string RankJob::request(const std::string& message) {
  if (ended_) throw RankJobLost("the run's MPI job has ended (" + describe_exit(exit_status_) + ")");
  link_->socket.send(zmq::buffer(message), zmq::send_flags::none);
  const std::string reply = receive(std::chrono::steady_clock::time_point::max());
  if (reply.empty()) throw std::runtime_error("the run's MPI job gave an empty answer");
  if (static_cast<link::Status>(reply[0]) != link::Status::ok) throw std::runtime_error(reply.substr(1));
  return reply.substr(1);
}

std::string RankJob::receive(std::chrono::steady_clock::time_point deadline) {
  for (;;) {
    zmq::pollitem_t item{link_->socket.handle(), 0, ZMQ_POLLIN, 0};
    zmq::poll(&item, 1, std::chrono::milliseconds(200));
    if ((item.revents & ZMQ_POLLIN) != 0) {
      zmq::message_t m;
      if (link_->socket.recv(m)) return m.to_string();
    }
    if (job_ended())
      throw RankJobLost("the run's MPI job ended (" + describe_exit(exit_status_) + ")" + last_output());
    if (cancelled_ && cancelled_())
      throw RankJobLost("the server shuts down while its MPI job has not answered");
    if (std::chrono::steady_clock::now() > deadline)
      throw RankJobLost("no answer from the run's MPI job in time");
  }
}

bool RankJob::job_ended() {
  if (ended_ || pid_ <= 0) return true;
  int status = 0;
  if (::waitpid(pid_, &status, WNOHANG) == pid_) {
    ended_ = true;
    exit_status_ = status;
  }
  return ended_;
}

void RankJob::stop_job() {
  if (pid_ <= 0 || job_ended()) return;
  ::kill(-pid_, SIGTERM);
  for (int k = 0; k < 50 && !job_ended(); ++k) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  if (job_ended()) return;
  ::kill(-pid_, SIGKILL);
  int status = 0;
  ::waitpid(pid_, &status, 0);
  ended_ = true;
  exit_status_ = status;
}

std::string RankJob::last_output() const {
  std::ifstream in(output_file_, std::ios::binary);
  if (!in) return "";
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  const std::streamoff from = size > 1500 ? size - 1500 : 0;
  in.seekg(from);
  std::string tail(static_cast<std::size_t>(size - from), '\0');
  in.read(tail.data(), static_cast<std::streamsize>(tail.size()));
  return "; the end of its output (" + output_file_ + "):\n" + tail;
}

}  // namespace chute::server
