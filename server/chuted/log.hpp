#pragma once
// The server's log: timestamped lines on stderr (fmt). Every line is made
// printable first (control bytes escaped, cut to kMaxLogLine), so that a
// client's strings can neither forge a line nor flood one; refusals of
// requests are rate-limited (RefusalLog).
#include <fmt/chrono.h>
#include <fmt/format.h>

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <string>
#include <string_view>

namespace chute::server {

inline constexpr std::size_t kMaxLogLine = 1000;  // bytes of a line's text, after escaping
inline constexpr std::size_t kMaxEchoed = 300;    // bytes of a client's string echoed in a reply

// `text` with every byte outside printable ASCII written as \n, \r, \t or
// \xNN (a backslash as \\), cut to at most `max_bytes` with a note of how
// long it was.
std::string printable(std::string_view text, std::size_t max_bytes);

// Never throws: a line that cannot be written is lost.
void log_line(const char* level, const std::string& text);
// Where the lines go: stderr unless a test sets a sink (empty: stderr again).
void set_log_sink(std::function<void(const std::string& line)> sink);

template <class... Args>
void log_info(fmt::format_string<Args...> f, Args&&... args) {
  log_line("info", fmt::format(f, std::forward<Args>(args)...));
}
template <class... Args>
void log_warn(fmt::format_string<Args...> f, Args&&... args) {
  log_line("warn", fmt::format(f, std::forward<Args>(args)...));
}
template <class... Args>
void log_error(fmt::format_string<Args...> f, Args&&... args) {
  log_line("error", fmt::format(f, std::forward<Args>(args)...));
}

// At most `per_second` refusals logged in any second; the ones not logged
// are counted, and the next logged one says how many there were.
class RefusalLog {
 public:
  explicit RefusalLog(int per_second = 10) : per_second_(per_second) {}
  // Logs the refusal, or counts it when this second's share is used up.
  void refused(const std::string& text,
               std::chrono::steady_clock::time_point now = std::chrono::steady_clock::now());
  std::uint64_t dropped_total() const { return dropped_total_; }

 private:
  int per_second_;
  std::chrono::steady_clock::time_point second_start_{};
  int in_this_second_ = 0;
  std::uint64_t dropped_ = 0, dropped_total_ = 0;
};

}  // namespace chute::server
