#include "chute_eventlog/event_log.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>
#include <zlib.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>

namespace chute::eventlog {

namespace {

std::string where(const std::string& path, std::int64_t index, std::uint64_t offset) {
  if (index < 0) return path;
  return path + ", record " + std::to_string(index) + " at byte " + std::to_string(offset);
}

std::uint32_t checksum(const unsigned char* data, std::size_t size) {
  return static_cast<std::uint32_t>(crc32(crc32(0L, Z_NULL, 0), data, static_cast<uInt>(size)));
}

struct Parsed {
  std::uint64_t end = 0;  // offset after the record
  std::string error;      // empty: a valid record
  bool intact = false;    // framing and checksum hold (the record itself may still not parse)
};

// The record at `offset`; `record` may be null to test the framing alone.
Parsed parse_at(const std::string& bytes, std::uint64_t offset, v1::EventRecord* record) {
  // The length is decoded here, not by protobuf, to tell a length cut short
  // by the end of the file (a torn write) from a malformed one.
  std::uint64_t length = 0, p = offset;
  for (int shift = 0;; shift += 7) {
    if (p >= bytes.size()) return {0, "its length is cut short by the end of the file"};
    if (shift >= 64) return {0, "malformed length"};
    const auto byte = static_cast<unsigned char>(bytes[p++]);
    length |= static_cast<std::uint64_t>(byte & 0x7fu) << shift;
    if ((byte & 0x80u) == 0) break;
  }
  if (length == 0 || length > kMaxRecordBytes)
    return {0, "length " + std::to_string(length) + " outside [1, " + std::to_string(kMaxRecordBytes) + "]"};
  const std::uint64_t end = p + length + 4;
  if (end > bytes.size())
    return {0, "cut short: " + std::to_string(end - offset) + " bytes long, " +
                   std::to_string(bytes.size() - offset) + " left in the file"};
  const auto* data = reinterpret_cast<const unsigned char*>(bytes.data()) + p;
  std::uint32_t stored = 0;
  for (std::uint64_t k = 0; k < 4; ++k) stored |= static_cast<std::uint32_t>(data[length + k]) << (8 * k);
  if (stored != checksum(data, length)) return {0, "checksum mismatch"};
  if (record != nullptr && !record->ParseFromArray(data, static_cast<int>(length)))
    return {0, "checksum holds but the bytes are no chute.v1.EventRecord", true};
  return {end, "", true};
}

// Where the first intact record after `offset` starts, if any. A torn write
// leaves nothing intact after it, so one found means damage in the middle
// (a corrupt length would otherwise pass for a record cut short).
std::optional<std::uint64_t> next_intact(const std::string& bytes, std::uint64_t offset) {
  for (std::uint64_t p = offset + 1; p < bytes.size(); ++p)
    if (parse_at(bytes, p, nullptr).intact) return p;
  return std::nullopt;
}

void sync_folder_of(const std::string& path) {
  std::filesystem::path folder = std::filesystem::path(path).parent_path();
  if (folder.empty()) folder = ".";
  const int fd = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  const bool ok = fd >= 0 && ::fsync(fd) == 0;
  const int err = errno;
  if (fd >= 0) ::close(fd);
  if (!ok) throw EventLogError(path, -1, 0, std::string("cannot sync its folder: ") + std::strerror(err));
}

}  // namespace

EventLogError::EventLogError(const std::string& path, std::int64_t record_index, std::uint64_t byte_offset,
                             const std::string& reason)
    : std::runtime_error("event log " + where(path, record_index, byte_offset) + ": " + reason),
      record_index_(record_index),
      byte_offset_(byte_offset) {}

EventLog read_event_log(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw EventLogError(path, -1, 0, std::string("cannot open: ") + std::strerror(errno));
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw EventLogError(path, -1, 0, "cannot read");

  EventLog log;
  log.file_bytes = bytes.size();
  std::uint64_t offset = 0;
  while (offset < bytes.size()) {
    v1::EventRecord record;
    const Parsed r = parse_at(bytes, offset, &record);
    if (r.error.empty()) {
      log.records.push_back(std::move(record));
      offset = r.end;
      continue;
    }
    const auto index = static_cast<std::int64_t>(log.records.size());
    if (r.intact) throw EventLogError(path, index, offset, r.error);
    if (const auto next = next_intact(bytes, offset))
      throw EventLogError(path, index, offset,
                          r.error + "; an intact record follows at byte " + std::to_string(*next));
    log.tail_damaged = true;
    log.tail_reason = where(path, index, offset) + ": " + r.error;
    break;
  }
  log.valid_bytes = offset;
  return log;
}

EventLogWriter::EventLogWriter(const std::string& path) : path_(path) {
  bool created = true;
  fd_ = ::open(path.c_str(), O_WRONLY | O_APPEND | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd_ < 0 && errno == EEXIST) {
    created = false;
    fd_ = ::open(path.c_str(), O_WRONLY | O_APPEND | O_CLOEXEC);
  }
  if (fd_ < 0)
    throw EventLogError(path, -1, 0, std::string("cannot open for appending: ") + std::strerror(errno));
  try {  // a throwing constructor runs no destructor: close here
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0)
      throw EventLogError(path, -1, 0,
                          "locked by another writer (" + std::string(std::strerror(errno)) + ")");
    recovered_ = read_event_log(path);
    if (recovered_.tail_damaged &&
        (::ftruncate(fd_, static_cast<off_t>(recovered_.valid_bytes)) != 0 || ::fdatasync(fd_) != 0))
      throw EventLogError(path, -1, 0,
                          std::string("cannot cut off the damaged tail: ") + std::strerror(errno));
    if (created) sync_folder_of(path);
  } catch (...) {
    ::close(fd_);
    throw;
  }
  size_ = recovered_.valid_bytes;
  records_ = static_cast<std::int64_t>(recovered_.records.size());
}

EventLogWriter::~EventLogWriter() {
  if (fd_ >= 0) ::close(fd_);
}

void EventLogWriter::append(const v1::EventRecord& record) {
  if (fd_ < 0)
    throw EventLogError(path_, records_, size_, "closed after an earlier failed append; reopen it");
  const std::string payload = record.SerializeAsString();
  // An empty record is refused so that a zero-filled tail never reads as records.
  if (payload.empty() || payload.size() > kMaxRecordBytes)
    throw EventLogError(path_, records_, size_, "a record of " + std::to_string(payload.size()) + " bytes");
  std::string bytes;
  for (std::uint64_t n = payload.size();;) {
    const auto low = static_cast<unsigned char>(n & 0x7fu);
    n >>= 7;
    bytes.push_back(static_cast<char>(n != 0 ? (low | 0x80u) : low));
    if (n == 0) break;
  }
  bytes += payload;
  const std::uint32_t crc = checksum(reinterpret_cast<const unsigned char*>(payload.data()), payload.size());
  for (int k = 0; k < 4; ++k) bytes.push_back(static_cast<char>((crc >> (8 * k)) & 0xffu));

  auto fail = [&](const char* what) {
    const std::string reason = std::string(what) + ": " + std::strerror(errno);
    // After a failed write or sync the kernel's view of the file is not to
    // be trusted: cut back to the last acknowledged record and stop.
    static_cast<void>(::ftruncate(fd_, static_cast<off_t>(size_)));
    ::close(fd_);
    fd_ = -1;
    throw EventLogError(path_, records_, size_, reason);
  };
  for (std::size_t done = 0; done < bytes.size();) {
    const ssize_t n = ::write(fd_, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) fail("cannot write");
    done += static_cast<std::size_t>(n);
  }
  // fdatasync also flushes the file size, which is all the metadata a reader needs.
  if (::fdatasync(fd_) != 0) fail("cannot sync");
  size_ += bytes.size();
  ++records_;
}

}  // namespace chute::eventlog
