#pragma once
// A program run as a child process by the end-to-end suites.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace server_test {

// A child process; argv[0] is the program. stdout goes to a pipe when
// `capture` is set (read by finish()), stderr is the test's.
class Child {
 public:
  Child(const std::vector<std::string>& argv, bool capture) {
    int fds[2] = {-1, -1};
    if (capture && ::pipe(fds) != 0) throw std::runtime_error("pipe failed");
    pid_ = ::fork();
    if (pid_ == 0) {
      if (capture) {
        ::dup2(fds[1], STDOUT_FILENO);
        ::close(fds[0]);
        ::close(fds[1]);
      }
      std::vector<char*> args;
      for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
      args.push_back(nullptr);
      ::execv(args[0], args.data());
      std::_Exit(127);
    }
    if (capture) {
      ::close(fds[1]);
      out_fd_ = fds[0];
    }
  }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;
  ~Child() {
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
    if (out_fd_ >= 0) ::close(out_fd_);
  }
  // Reads stdout to its end, then waits; the exit status (waitpid's).
  int finish() {
    if (out_fd_ >= 0) {
      char buf[4096];
      for (ssize_t n; (n = ::read(out_fd_, buf, sizeof buf)) > 0;)
        out.append(buf, static_cast<std::size_t>(n));
      ::close(out_fd_);
      out_fd_ = -1;
    }
    int status = 0;
    ::waitpid(pid_, &status, 0);
    pid_ = -1;
    return status;
  }
  // Without captured stdout: the exit status, or nullopt if still running
  // after the timeout.
  std::optional<int> wait_for(std::chrono::milliseconds timeout) {
    const auto until = std::chrono::steady_clock::now() + timeout;
    for (;;) {
      int status = 0;
      if (::waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        return status;
      }
      if (std::chrono::steady_clock::now() > until) return std::nullopt;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }
  // Sends `signal` (SIGINT: what Ctrl-C does) and leaves the child running.
  void send(int signal) const { ::kill(pid_, signal); }
  std::string out;

 private:
  pid_t pid_ = -1;
  int out_fd_ = -1;
};

inline bool exited_zero(int status) { return WIFEXITED(status) && WEXITSTATUS(status) == 0; }

}  // namespace server_test
