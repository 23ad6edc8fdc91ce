#include "chuted/options.hpp"

#include <google/protobuf/struct.pb.h>
#include <google/protobuf/util/json_util.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>

#include "chuted/run_dir.hpp"

namespace chute::server {

namespace {

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

std::map<std::string, std::string> parse(const std::string& path, const std::string& text) {
  std::map<std::string, std::string> values;
  if (trim(text).rfind('{', 0) == 0) {
    google::protobuf::Struct s;
    const auto status = google::protobuf::util::JsonStringToMessage(text, &s);
    if (!status.ok()) throw std::runtime_error(path + ": not valid JSON: " + std::string(status.message()));
    for (const auto& [key, value] : s.fields()) {
      if (value.kind_case() == google::protobuf::Value::kStringValue)
        values[key] = value.string_value();
      else if (value.kind_case() == google::protobuf::Value::kNumberValue)
        values[key] = std::to_string(std::llround(value.number_value()));
      else
        throw std::runtime_error(path + ": " + key + ": expected a string or a number");
    }
    return values;
  }
  std::istringstream in(text);
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    line = trim(line.substr(0, line.find('#')));
    if (line.empty()) continue;
    const auto eq = line.find('=');
    if (eq == std::string::npos)
      throw std::runtime_error(path + ":" + std::to_string(n) + ": expected key = value");
    values[trim(line.substr(0, eq))] = trim(line.substr(eq + 1));
  }
  return values;
}

// A config value that must be a whole number of at least `least` (and fit
// an int when `as_int`); the error names the file and the key.
long long whole_number(const std::string& path, const std::string& key, const std::string& value,
                       long long least, const std::string& least_says, bool as_int = false) {
  long long parsed = 0;
  try {
    std::size_t used = 0;
    parsed = std::stoll(value, &used);
    if (used != value.size() || (as_int && parsed > std::numeric_limits<int>::max()))
      throw std::invalid_argument(value);
  } catch (const std::exception&) {
    throw std::runtime_error(path + ": " + key + ": expected a whole number, got " + value);
  }
  if (parsed < least) throw std::runtime_error(path + ": " + key + ": " + least_says);
  return parsed;
}

}  // namespace

void apply_config_file(const std::string& path, ServerOptions& options,
                       const std::vector<std::string>& keep) {
  const auto kept = [&](const std::string& key) {
    return std::find(keep.begin(), keep.end(), key) != keep.end();
  };
  for (const auto& [name, value] : parse(path, read_file(path))) {
    std::string key = name;
    std::replace(key.begin(), key.end(), '_', '-');
    if (kept(key)) continue;
    if (key == "commands") {
      options.commands = value;
    } else if (key == "stream") {
      options.stream = value;
    } else if (key == "run-dir") {
      options.run_dir = value;
    } else if (key == "threads") {
      try {
        options.threads = std::stoi(value);
      } catch (const std::exception&) {
        throw std::runtime_error(path + ": threads: expected a whole number, got " + value);
      }
      if (options.threads < 1) throw std::runtime_error(path + ": threads: must be at least 1");
    } else if (key == "max-runs") {
      options.max_runs =
          static_cast<int>(whole_number(path, key, value, 0, "must be 0 (cores / threads) or more", true));
    } else if (key == "max-request-bytes") {
      options.max_request_bytes = whole_number(path, key, value, 1, "must be at least 1, got " + value);
    } else if (key == "max-particles") {
      options.max_particles = whole_number(path, key, value, 1, "must be at least 1, got " + value);
    } else if (key == "max-total-particles") {
      options.max_total_particles = whole_number(path, key, value, 1, "must be at least 1, got " + value);
    } else if (key == "max-run-memory" || key == "max-total-memory") {
      std::string bytes = value;
      if (!CLI::AsSizeValue(true)(bytes).empty())
        throw std::runtime_error(path + ": " + key + ": expected a size (4GB, 512MiB or bytes), got " +
                                 value);
      (key == "max-run-memory" ? options.max_run_memory : options.max_total_memory) =
          whole_number(path, key, bytes, 0, "must be 0 (from the machine's memory) or more, got " + value);
    } else if (key == "curve-key") {
      options.curve_key = value;
    } else if (key == "curve-allow") {
      options.curve_allow = value;
    } else if (key == "admin-keys") {
      options.admin_keys = value;
    } else if (key == "insecure-no-auth") {
      if (value != "true" && value != "false")
        throw std::runtime_error(path + ": insecure-no-auth: expected true or false, got " + value);
      options.insecure_no_auth = value == "true";
    } else if (key == "mpirun") {
      options.mpirun = value;
    } else if (key == "mpirun-args") {
      options.mpirun_args = value;
    } else if (key == "ranks-program") {
      options.ranks_program = value;
    } else if (key == "rank-link-address") {
      options.rank_link_address = value;
    } else {
      throw std::runtime_error(path + ": unknown key " + key +
                               " (expected commands, stream, run-dir, threads, max-runs, max-request-bytes, "
                               "max-particles, max-total-particles, max-run-memory, max-total-memory, "
                               "curve-key, curve-allow, admin-keys, insecure-no-auth, mpirun, mpirun-args, "
                               "ranks-program, rank-link-address)");
    }
  }
}

}  // namespace chute::server
