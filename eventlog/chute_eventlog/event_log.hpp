#pragma once
// A run's event log: an append-only file of records, each
//
//   varint length | length bytes of a serialized chute.v1.EventRecord | CRC-32 of those bytes (4, little
//   endian)
//
// A command is appended and synced before it is acknowledged, so a crash
// can only damage the last record, and that one was never acknowledged: a
// damaged tail is reported (and cut off when the log is reopened for
// appending), while damage before an intact record is an error.
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "chute/v1/event_log.pb.h"

namespace chute::eventlog {

// A log that cannot be used: damage before the tail (naming the record's
// index and byte offset), or a file that cannot be opened, locked or written.
class EventLogError : public std::runtime_error {
 public:
  EventLogError(const std::string& path, std::int64_t record_index, std::uint64_t byte_offset,
                const std::string& reason);
  std::int64_t record_index() const { return record_index_; }  // -1 when not about a record
  std::uint64_t byte_offset() const { return byte_offset_; }

 private:
  std::int64_t record_index_;
  std::uint64_t byte_offset_;
};

struct EventLog {
  std::vector<v1::EventRecord> records;
  std::uint64_t valid_bytes = 0;  // the valid records end here
  std::uint64_t file_bytes = 0;
  // The bytes after valid_bytes hold no readable record (a write cut short
  // by a kill or a crash); tail_reason says what was wrong with them.
  bool tail_damaged = false;
  std::string tail_reason;
};

// Records are at most this long: a corrupt length is caught as such, not
// read as a huge record (commands are well under a kilobyte).
inline constexpr std::uint64_t kMaxRecordBytes = 1 << 20;

// Every valid record; a damaged tail is reported, not thrown.
EventLog read_event_log(const std::string& path);

class EventLogWriter {
 public:
  // Opens the log for appending, creating it if absent (its folder is then
  // synced so that the file survives a crash). A damaged tail is cut off
  // first; damage before it throws. An exclusive lock keeps a second writer
  // (a server started twice) from interleaving records.
  explicit EventLogWriter(const std::string& path);
  ~EventLogWriter();
  EventLogWriter(const EventLogWriter&) = delete;
  EventLogWriter& operator=(const EventLogWriter&) = delete;

  // Writes the record and waits until it is on disk. If the write fails
  // the file is cut back to the previous record before throwing.
  void append(const v1::EventRecord& record);

  // What the log held when opened (with a damaged tail already cut off).
  const EventLog& recovered() const { return recovered_; }
  std::uint64_t size_bytes() const { return size_; }

 private:
  std::string path_;
  int fd_ = -1;
  std::uint64_t size_ = 0;
  std::int64_t records_ = 0;
  EventLog recovered_;
};

}  // namespace chute::eventlog
