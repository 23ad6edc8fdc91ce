#include "chuted/run_dir.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace chute::server {

namespace fs = std::filesystem;

RunPaths run_paths(const std::string& run_dir, const std::string& run_id) {
  const std::string d = (fs::path(run_dir) / run_id).string();
  return {d,
          d + "/scene.json",
          d + "/events.log",
          d + "/checkpoint.h5",
          d + "/final.h5",
          d + "/finished",
          d + "/origin.h5",
          d + "/ranks-start.h5",
          d + "/ranks.log"};
}

std::string RunPaths::kept_checkpoint(std::int64_t step) const {
  return dir + "/checkpoint-" + std::to_string(step) + ".h5";
}

std::string RunPaths::snapshots(std::int64_t first_step) const {
  return dir +
         (first_step == 0 ? std::string("/snapshots") : "/snapshots-from-" + std::to_string(first_step));
}

long run_number(const std::string& run_id) {
  const std::string prefix = "run-";
  if (run_id.size() <= prefix.size() || run_id.compare(0, prefix.size(), prefix) != 0) return 0;
  const std::string digits = run_id.substr(prefix.size());
  if (digits.size() > 15 ||
      !std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; }))
    return 0;
  if (digits[0] == '0') return 0;
  return std::stol(digits);
}

std::string run_id_for(long number) { return "run-" + std::to_string(number); }

std::vector<std::string> list_runs(const std::string& run_dir) {
  std::vector<long> numbers;
  std::error_code ec;
  if (!fs::is_directory(run_dir, ec)) return {};
  for (const auto& entry : fs::directory_iterator(run_dir, ec)) {
    if (!entry.is_directory()) continue;
    const long n = run_number(entry.path().filename().string());
    if (n > 0) numbers.push_back(n);
  }
  std::sort(numbers.begin(), numbers.end());
  std::vector<std::string> ids;
  for (long n : numbers) ids.push_back(run_id_for(n));
  return ids;
}

long next_run_number(const std::string& run_dir) {
  long highest = 0;
  for (const auto& id : list_runs(run_dir)) highest = std::max(highest, run_number(id));
  return highest + 1;
}

std::string ended_marker(v1::RunPhase phase, std::int64_t step, const std::string& reason) {
  const char* name = phase == v1::RUN_PHASE_STOPPED  ? "stopped"
                     : phase == v1::RUN_PHASE_FAILED ? "failed"
                                                     : "finished";
  return std::string(name) + " at step " + std::to_string(step) + ": " + reason + "\n";
}

EndedMarker parse_ended_marker(const std::string& text) {
  EndedMarker m;
  std::string line = text.substr(0, text.find('\n'));
  const auto word = line.substr(0, line.find(' '));
  const std::string at = " at step ";
  const auto at_pos = line.find(at);
  const auto colon = line.find(": ", at_pos == std::string::npos ? 0 : at_pos);
  if ((word == "finished" || word == "stopped" || word == "failed") && at_pos == word.size() &&
      colon != std::string::npos) {
    m.phase = word == "stopped"  ? v1::RUN_PHASE_STOPPED
              : word == "failed" ? v1::RUN_PHASE_FAILED
                                 : v1::RUN_PHASE_FINISHED;
    try {
      m.step = std::stoll(line.substr(at_pos + at.size(), colon - at_pos - at.size()));
    } catch (const std::exception&) {
      m.step = 0;
    }
    m.reason = line.substr(colon + 2);
    return m;
  }
  // The reason alone.
  m.reason = line;
  if (line.rfind("failed: ", 0) == 0) {
    m.phase = v1::RUN_PHASE_FAILED;
    m.reason = line.substr(8);
  } else if (line.rfind("stopped", 0) == 0) {
    m.phase = v1::RUN_PHASE_STOPPED;
  }
  return m;
}

void write_file_atomic(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw std::runtime_error(tmp + ": cannot create");
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n <= 0) {
      ::close(fd);
      throw std::runtime_error(tmp + ": write failed");
    }
    done += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0 || ::close(fd) != 0) throw std::runtime_error(tmp + ": sync failed");
  if (std::rename(tmp.c_str(), path.c_str()) != 0) throw std::runtime_error(path + ": rename failed");
  sync_directory(fs::path(path).parent_path().string());
}

void sync_directory(const std::string& path) {
  const int dir = ::open(path.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir >= 0) {
    ::fsync(dir);
    ::close(dir);
  }
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

bool exists(const std::string& path) {
  std::error_code ec;
  return fs::exists(path, ec);
}

}  // namespace chute::server
