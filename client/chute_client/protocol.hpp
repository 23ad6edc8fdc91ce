#pragma once
// Scripted tilt protocols: one command per line, '#' comments, blank lines
// ignored. The whole file is parsed before anything is sent; an error names
// the line. A protocol is a schedule on the run's own clock: `run 5 tau`
// then `tilt 20` tilts exactly 5 tau after the previous command, whatever
// the machine's speed (protocol_runner.hpp). Grammar (see client/README.md):
//   start [preset=NAME] [scene=FILE] [n=N] [theta=DEG] [time=TAU]
//         [from=RUN [at_step=S] | checkpoint=FILE | data=FILE]
//   wait steady | wait rest | wait finished | wait T tau
//   wait steady|rest within T tau   (held where found, or T tau on if not)
//   run T tau                       (as wait T tau: let the run go on T tau)
//   record FILE.h5                  (records in the background until the end)
//   tilt DEG [rate=DEG_PER_TAU]
//   pause | resume | checkpoint | stop
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "chute_client/requests.hpp"

namespace chute::client {

struct ProtocolStep {
  enum class Kind { Start, WaitState, WaitTime, Record, Tilt, Pause, Resume, Checkpoint, Stop };
  Kind kind{};
  int line = 0;
  StartOptions start;            // Start
  std::string state;             // WaitState: steady, rest, finished
  std::optional<double> within;  // WaitState steady or rest: the longest wait [tau]
  double duration = 0;           // WaitTime [tau]
  std::string path;              // Record
  double theta = 0;              // Tilt
  std::optional<double> rate;    // Tilt
};

class ProtocolError : public std::runtime_error {
 public:
  ProtocolError(int line, const std::string& message)
      : std::runtime_error("line " + std::to_string(line) + ": " + message), line_(line) {}
  int line() const { return line_; }

 private:
  int line_;
};

std::vector<ProtocolStep> parse_protocol(const std::string& text);
// A protocol whose start (and recording) someone else provides, as a
// campaign's point does: those lines are refused with the reason given.
struct ProtocolRules {
  bool needs_start = true;
  bool allow_record = true;
  std::string why_no_start, why_no_record;
};
std::vector<ProtocolStep> parse_protocol(const std::string& text, const ProtocolRules& rules);
// Throws ClientError(kUsage) for an unreadable file, naming the file and line.
std::vector<ProtocolStep> load_protocol(const std::string& path);

}  // namespace chute::client
