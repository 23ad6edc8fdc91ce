// The event log survives a kill mid-write: every record before the torn
// one reads back, the torn tail is reported (not thrown) and cut off on
// reopening, while damage before an intact record is an error naming it.
#include <google/protobuf/util/message_differencer.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>

#include "chute_eventlog/event_log.hpp"
#include "test_util.hpp"

namespace {

using namespace chute::eventlog;
using google::protobuf::util::MessageDifferencer;

chute::v1::EventRecord record(int k) {
  chute::v1::EventRecord r;
  r.mutable_command()->set_request_id(static_cast<std::uint64_t>(k));
  auto* tilt = r.mutable_command()->mutable_set_tilt();
  tilt->set_run_id("run-1");
  tilt->set_tilt_deg(18.0 + k);
  if (k % 2 == 1) tilt->set_ramp_rate_deg_per_tau(0.5);
  r.set_step(1000 * k);
  r.set_wall_time_unix_ns(1'700'000'000'000'000'000 + k);
  return r;
}

class EventLogTest : public chute::testing::TempDirTest {
 protected:
  // Writes `count` records; offsets_[k] is where record k starts, offsets_[count] the end.
  void write_log(int count) {
    EventLogWriter writer(log_path());
    offsets_ = {writer.size_bytes()};
    for (int k = 0; k < count; ++k) {
      writer.append(record(k));
      offsets_.push_back(writer.size_bytes());
    }
    std::ifstream in(log_path(), std::ios::binary);
    bytes_.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    ASSERT_EQ(bytes_.size(), offsets_.back());
  }
  void rewrite(const std::string& bytes) const { std::ofstream(log_path(), std::ios::binary) << bytes; }
  std::string log_path() const { return file("events.log"); }

  static void expect_records(const EventLog& log, int count) {
    ASSERT_EQ(log.records.size(), static_cast<std::size_t>(count));
    for (int k = 0; k < count; ++k)
      EXPECT_TRUE(MessageDifferencer::Equals(log.records[static_cast<std::size_t>(k)], record(k))) << k;
  }

  std::vector<std::uint64_t> offsets_;
  std::string bytes_;
};

TEST_F(EventLogTest, RoundTrip) {
  write_log(5);
  const EventLog log = read_event_log(log_path());
  expect_records(log, 5);
  EXPECT_FALSE(log.tail_damaged);
  EXPECT_EQ(log.valid_bytes, bytes_.size());
}

TEST_F(EventLogTest, TruncationAnywhereInTheLastRecordIsADamagedTail) {
  write_log(4);
  const std::uint64_t last = offsets_[3];
  // Cut exactly before the last record, the log is clean with one record fewer.
  for (std::uint64_t cut = last; cut < bytes_.size(); ++cut) {
    rewrite(bytes_.substr(0, cut));
    const EventLog log = read_event_log(log_path());
    expect_records(log, 3);
    EXPECT_EQ(log.tail_damaged, cut > last) << "cut at " << cut;
    EXPECT_EQ(log.valid_bytes, last);
    EXPECT_EQ(log.file_bytes, cut);
  }
}

TEST_F(EventLogTest, AFlippedByteInTheMiddleIsAnErrorNamingTheRecord) {
  write_log(4);
  for (std::uint64_t at = offsets_[1]; at < offsets_[2]; ++at) {
    std::string damaged = bytes_;
    damaged[at] = static_cast<char>(damaged[at] ^ 0x5a);
    rewrite(damaged);
    try {
      read_event_log(log_path());
      ADD_FAILURE() << "byte " << at << " flipped unnoticed";
    } catch (const EventLogError& e) {
      EXPECT_EQ(e.record_index(), 1) << e.what();
      EXPECT_EQ(e.byte_offset(), offsets_[1]) << e.what();
    }
  }
  // In the last record the same damage cannot be told from a torn write.
  std::string damaged = bytes_;
  damaged[offsets_[3] + 2] = static_cast<char>(damaged[offsets_[3] + 2] ^ 0x5a);
  rewrite(damaged);
  const EventLog log = read_event_log(log_path());
  expect_records(log, 3);
  EXPECT_TRUE(log.tail_damaged);
}

TEST_F(EventLogTest, AZeroFilledTailIsADamagedTail) {
  write_log(3);
  rewrite(bytes_ + std::string(4096, '\0'));
  const EventLog log = read_event_log(log_path());
  expect_records(log, 3);
  EXPECT_TRUE(log.tail_damaged);
}

TEST_F(EventLogTest, AppendAfterADamagedTailCutsItOff) {
  write_log(3);
  rewrite(bytes_.substr(0, offsets_[2] + 3));
  {
    EventLogWriter writer(log_path());
    expect_records(writer.recovered(), 2);
    EXPECT_TRUE(writer.recovered().tail_damaged);
    EXPECT_EQ(writer.size_bytes(), offsets_[2]);
    writer.append(record(2));
  }
  const EventLog log = read_event_log(log_path());
  expect_records(log, 3);
  EXPECT_FALSE(log.tail_damaged);
}

TEST_F(EventLogTest, AppendRefusesDamageInTheMiddle) {
  write_log(3);
  std::string damaged = bytes_;
  damaged[offsets_[0] + 3] = static_cast<char>(damaged[offsets_[0] + 3] ^ 0x01);
  rewrite(damaged);
  EXPECT_THROW(EventLogWriter{log_path()}, EventLogError);
  EXPECT_EQ(std::filesystem::file_size(log_path()), bytes_.size()) << "left as found";
}

TEST_F(EventLogTest, OneWriterAtATime) {
  EventLogWriter first(log_path());
  EXPECT_THROW(EventLogWriter{log_path()}, EventLogError);
}

TEST_F(EventLogTest, EmptyRecordsAreRefused) {
  EventLogWriter writer(log_path());
  EXPECT_THROW(writer.append(chute::v1::EventRecord{}), EventLogError);
  EXPECT_EQ(writer.size_bytes(), 0u);
}

TEST_F(EventLogTest, AMissingLogIsAnError) {
  EXPECT_THROW(read_event_log(file("absent.log")), EventLogError);
}

}  // namespace
