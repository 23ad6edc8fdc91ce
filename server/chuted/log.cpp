#include "chuted/log.hpp"

#include <mutex>

namespace chute::server {

void log_line(const char* level, const std::string& text) {
  static std::mutex mutex;
  const auto now = std::chrono::floor<std::chrono::milliseconds>(std::chrono::system_clock::now());
  std::lock_guard lock(mutex);
  fmt::print(stderr, "{:%Y-%m-%dT%H:%M:%S} chuted {}: {}\n", now, level, text);
  std::fflush(stderr);
}

}  // namespace chute::server
