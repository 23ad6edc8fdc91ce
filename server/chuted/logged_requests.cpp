#include "chuted/logged_requests.hpp"

#include <google/protobuf/io/coded_stream.h>
#include <google/protobuf/io/zero_copy_stream_impl_lite.h>

namespace chute::server {

namespace {

// Deterministic, so that the bytes of one Request compare equal.
std::string bytes_of(const v1::Request& request) {
  std::string bytes;
  google::protobuf::io::StringOutputStream stream(&bytes);
  google::protobuf::io::CodedOutputStream out(&stream);
  out.SetSerializationDeterministic(true);
  request.SerializeToCodedStream(&out);
  out.Trim();
  return bytes;
}

}  // namespace

void LoggedRequests::add_all(const std::vector<v1::EventRecord>& records) {
  for (const v1::EventRecord& r : records) add(r);
}

void LoggedRequests::add(const v1::EventRecord& record) {
  const v1::Request& request = record.command();
  if (request.request_id() == 0 || request.command_case() == v1::Request::kStartRun) return;
  std::lock_guard lock(mutex_);
  by_id_.emplace(request.request_id(), Logged{bytes_of(request), record.step()});
}

std::optional<std::int64_t> LoggedRequests::logged_step(const v1::Request& request) const {
  if (request.request_id() == 0) return std::nullopt;
  const std::string bytes = bytes_of(request);
  std::lock_guard lock(mutex_);
  const auto [first, last] = by_id_.equal_range(request.request_id());
  for (auto it = first; it != last; ++it)
    if (it->second.bytes == bytes) return it->second.step;
  return std::nullopt;
}

}  // namespace chute::server
