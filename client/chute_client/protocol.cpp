#include "chute_client/protocol.hpp"

#include <charconv>
#include <fstream>
#include <sstream>

#include "chute_client/errors.hpp"
#include "chute_proto/command_values.hpp"

namespace chute::client {

namespace {

std::vector<std::string> words_of(const std::string& line) {
  std::istringstream in(line.substr(0, line.find('#')));
  std::vector<std::string> words;
  for (std::string w; in >> w;) words.push_back(w);
  return words;
}

double number(const std::string& text, const std::string& what, int line) {
  std::size_t used = 0;
  double value = 0;
  try {
    value = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size() || text.empty())
    throw ProtocolError(line, what + ": '" + text + "' is not a number");
  return value;
}

long long integer(const std::string& text, const std::string& what, int line) {
  long long value = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || end != text.data() + text.size())
    throw ProtocolError(line, what + ": '" + text + "' is not an integer");
  return value;
}

std::pair<std::string, std::string> key_value(const std::string& word, int line) {
  const auto eq = word.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == word.size())
    throw ProtocolError(line, "expected key=value, got '" + word + "'");
  return {word.substr(0, eq), word.substr(eq + 1)};
}

double tau_duration(const std::vector<std::string>& w, int line) {
  if (w.size() != 3 || w[2] != "tau") throw ProtocolError(line, w[0] + ": expected '" + w[0] + " T tau'");
  const double t = number(w[1], w[0], line);
  if (!(t > 0)) throw ProtocolError(line, w[0] + ": the duration must be positive");
  return t;
}

}  // namespace

std::vector<ProtocolStep> parse_protocol(const std::string& text) {
  return parse_protocol(text, ProtocolRules{});
}

std::vector<ProtocolStep> parse_protocol(const std::string& text, const ProtocolRules& rules) {
  std::vector<ProtocolStep> steps;
  std::istringstream in(text);
  std::string raw;
  int line = 0;
  bool started = !rules.needs_start, recording = false;
  while (std::getline(in, raw)) {
    ++line;
    const std::vector<std::string> w = words_of(raw);
    if (w.empty()) continue;
    ProtocolStep step;
    step.line = line;
    const std::string& verb = w[0];
    if (verb != "start" && !started) throw ProtocolError(line, verb + " before start");
    if (verb == "start" && !rules.needs_start) throw ProtocolError(line, "start: " + rules.why_no_start);
    if (verb == "record" && !rules.allow_record) throw ProtocolError(line, "record: " + rules.why_no_record);
    if (verb == "start") {
      if (started) throw ProtocolError(line, "a protocol starts one run");
      started = true;
      step.kind = ProtocolStep::Kind::Start;
      for (std::size_t i = 1; i < w.size(); ++i) {
        const auto [key, value] = key_value(w[i], line);
        if (key == "preset")
          step.start.preset = value;
        else if (key == "scene")
          step.start.scene_file = value;
        else if (key == "n")
          step.start.n = integer(value, "n", line);
        else if (key == "theta")
          step.start.theta = number(value, "theta", line);
        else if (key == "time")
          step.start.run_time = number(value, "time", line);
        else if (key == "from")
          step.start.from_run = value;
        else if (key == "at_step")
          step.start.from_step = integer(value, "at_step", line);
        else if (key == "checkpoint")
          step.start.checkpoint_file = value;
        else if (key == "data")
          step.start.lammps_data_file = value;
        else
          throw ProtocolError(line, "start: unknown key '" + key +
                                        "' (preset, scene, n, theta, time, from, at_step, checkpoint, data)");
      }
      const StartOptions& o = step.start;
      if (!o.from_run.empty() + !o.checkpoint_file.empty() + !o.lammps_data_file.empty() > 1)
        throw ProtocolError(line, "start: give at most one of from, checkpoint, data");
      if (o.from_step && o.from_run.empty()) throw ProtocolError(line, "start: at_step needs from=RUN");
      if (!o.from_run.empty() && !o.preset.empty())
        throw ProtocolError(line, "start: a fork (from=RUN) takes the source run's scene, not a preset");
    } else if (verb == "wait") {
      const bool state = w.size() >= 2 && (w[1] == "steady" || w[1] == "rest" || w[1] == "finished");
      if (state && w.size() == 2) {
        step.kind = ProtocolStep::Kind::WaitState;
        step.state = w[1];
      } else if (state && w[1] != "finished" && w.size() == 5 && w[2] == "within") {
        step.kind = ProtocolStep::Kind::WaitState;
        step.state = w[1];
        step.within = tau_duration({w[2], w[3], w[4]}, line);
      } else if (w.size() == 3) {
        step.kind = ProtocolStep::Kind::WaitTime;
        step.duration = tau_duration(w, line);
      } else {
        throw ProtocolError(
            line, "wait: expected steady, rest or finished, 'steady|rest within T tau', or 'T tau'");
      }
    } else if (verb == "run") {
      step.kind = ProtocolStep::Kind::WaitTime;
      step.duration = tau_duration(w, line);
    } else if (verb == "record") {
      if (w.size() != 2) throw ProtocolError(line, "record: expected one file name");
      if (recording) throw ProtocolError(line, "record: already recording");
      recording = true;
      step.kind = ProtocolStep::Kind::Record;
      step.path = w[1];
    } else if (verb == "tilt") {
      if (w.size() < 2 || w.size() > 3)
        throw ProtocolError(line, "tilt: expected 'tilt DEG [rate=DEG_PER_TAU]'");
      step.kind = ProtocolStep::Kind::Tilt;
      step.theta = number(w[1], "tilt", line);
      if (w.size() == 3) {
        const auto [key, value] = key_value(w[2], line);
        if (key != "rate") throw ProtocolError(line, "tilt: unknown key '" + key + "' (rate)");
        step.rate = number(value, "rate", line);
        if (!proto::is_ramp_rate(*step.rate))
          throw ProtocolError(line, std::string("tilt: the rate ") + proto::kRampRateRule + ", got " + value);
      }
    } else if (verb == "pause" || verb == "resume" || verb == "checkpoint" || verb == "stop") {
      if (w.size() != 1) throw ProtocolError(line, verb + ": takes no arguments");
      step.kind = verb == "pause"    ? ProtocolStep::Kind::Pause
                  : verb == "resume" ? ProtocolStep::Kind::Resume
                  : verb == "stop"   ? ProtocolStep::Kind::Stop
                                     : ProtocolStep::Kind::Checkpoint;
    } else {
      throw ProtocolError(line, "unknown command '" + verb + "'");
    }
    steps.push_back(std::move(step));
  }
  if (steps.empty())
    throw ProtocolError(line, rules.needs_start ? "empty protocol (no start)" : "empty protocol");
  return steps;
}

std::vector<ProtocolStep> load_protocol(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ClientError(kUsage, "cannot read protocol file " + path);
  std::stringstream text;
  text << in.rdbuf();
  try {
    return parse_protocol(text.str());
  } catch (const ProtocolError& e) {
    throw ClientError(kUsage, path + ": " + e.what());
  }
}

}  // namespace chute::client
