#pragma once
// The requests a run has in its event log, by the request_id its client
// chose, so that a request sent again (its reply lost, or it came late
// through a slow network while the client tried again) is answered with
// the step it was logged at instead of being logged and applied twice. A
// copy is the same request_id with the same bytes: another client's
// request under the same id differs in its run, command or step and is
// taken as new. Requests with id 0 (the server's own Holds) are not kept.
#include <cstdint>
#include <mutex>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "chute/v1/event_log.pb.h"

namespace chute::server {

class LoggedRequests {
 public:
  LoggedRequests() = default;
  // Moved with its run's setup, before any thread shares it.
  LoggedRequests(LoggedRequests&& other) noexcept : by_id_(std::move(other.by_id_)) {}
  LoggedRequests& operator=(LoggedRequests&& other) noexcept {
    by_id_ = std::move(other.by_id_);
    return *this;
  }
  // The records of a log read from disk (a resumed run).
  void add_all(const std::vector<v1::EventRecord>& records);
  void add(const v1::EventRecord& record);
  // The step `request` was logged at, if this very request is logged.
  std::optional<std::int64_t> logged_step(const v1::Request& request) const;

 private:
  struct Logged {
    std::string bytes;  // the Request as logged
    std::int64_t step;
  };
  mutable std::mutex mutex_;  // the I/O thread (a queued run) and the run's thread
  std::unordered_multimap<std::uint64_t, Logged> by_id_;
};

}  // namespace chute::server
