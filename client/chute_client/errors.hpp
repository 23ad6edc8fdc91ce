#pragma once
// Exit codes of chutectl (documented in client/README.md and --help) and the
// exception that carries one up to main.
#include <stdexcept>
#include <string>

namespace chute::client {

enum ExitCode : int {
  kOk = 0,
  kServerError = 1,  // the server answered with an error (the message names the field)
  kUsage = 2,        // bad command line, scene file or protocol file
  kUnreachable = 3,  // the server could not be reached or did not answer in time
  kRunFailed = 4,    // the run failed
};

class ClientError : public std::runtime_error {
 public:
  ClientError(ExitCode code, const std::string& message, bool transient = false)
      : std::runtime_error(message), code_(code), transient_(transient) {}
  ExitCode code() const { return code_; }
  // A refusal the server said may not hold later (Error.transient: a full disk).
  bool transient() const { return transient_; }

 private:
  ExitCode code_;
  bool transient_;
};

}  // namespace chute::client
