#include "chuted/log.hpp"

#include <mutex>

namespace chute::server {

namespace {

std::mutex& log_mutex() {
  static std::mutex mutex;
  return mutex;
}

std::function<void(const std::string&)>& log_sink() {
  static std::function<void(const std::string&)> sink;
  return sink;
}

}  // namespace

std::string printable(std::string_view text, std::size_t max_bytes) {
  std::string out;
  out.reserve(std::min(text.size(), max_bytes) + 16);
  std::size_t used = 0;
  for (; used < text.size(); ++used) {
    const auto c = static_cast<unsigned char>(text[used]);
    std::string piece;
    if (c == '\n')
      piece = "\\n";
    else if (c == '\r')
      piece = "\\r";
    else if (c == '\t')
      piece = "\\t";
    else if (c == '\\')
      piece = "\\\\";
    else if (c < 0x20 || c >= 0x7f)
      piece = fmt::format("\\x{:02x}", c);
    else
      piece = std::string(1, static_cast<char>(c));
    if (out.size() + piece.size() > max_bytes) break;
    out += piece;
  }
  if (used < text.size()) out += fmt::format("... (cut: {} bytes in all)", text.size());
  return out;
}

void set_log_sink(std::function<void(const std::string&)> sink) {
  std::lock_guard lock(log_mutex());
  log_sink() = std::move(sink);
}

void log_line(const char* level, const std::string& text) {
  const auto now = std::chrono::floor<std::chrono::milliseconds>(std::chrono::system_clock::now());
  const std::string line =
      fmt::format("{:%Y-%m-%dT%H:%M:%S} chuted {}: {}", now, level, printable(text, kMaxLogLine));
  std::lock_guard lock(log_mutex());
  if (log_sink()) {
    log_sink()(line);
    return;
  }
  // A log that cannot be written (stderr on a full disk, past a file-size
  // limit, a closed pipe) loses the line, never the server: fmt::print
  // would throw from whichever thread logged.
  const std::string out = line + "\n";
  if (std::fwrite(out.data(), 1, out.size(), stderr) != out.size() || std::fflush(stderr) != 0)
    std::clearerr(stderr);
}

void RefusalLog::refused(const std::string& text, std::chrono::steady_clock::time_point now) {
  if (now - second_start_ >= std::chrono::seconds(1)) {
    second_start_ = now;
    in_this_second_ = 0;
  }
  if (in_this_second_ >= per_second_) {
    ++dropped_;
    ++dropped_total_;
    return;
  }
  ++in_this_second_;
  if (dropped_ > 0) {
    log_line("warn", fmt::format("{} (and {} refusals before it not logged: more than {} a second)", text,
                                 dropped_, per_second_));
    dropped_ = 0;
    return;
  }
  log_line("warn", text);
}

}  // namespace chute::server
