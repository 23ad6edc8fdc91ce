// A seeded random-input generator against every reader of outside input:
// request frames (parsed and checked as the server does), scene JSON, tilt
// protocols, campaign files and event logs. Inputs are valid examples with
// bytes flipped, inserted, deleted and cut, spliced with random bytes, and
// random bytes alone. Each reader must either accept an input or refuse it
// with its own error type: no other exception, no crash, no hang. The inputs
// coverage-guided fuzzing found (tests/fuzz.sh) are replayed as regressions.
// CHUTE_FUZZ_ITERATIONS (default 10000 per reader) runs longer on purpose;
// CHUTE_FUZZ_SEED picks another sequence. The figures go to RELIABILITY.md.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <random>
#include <string>
#include <vector>

#include "chute_client/campaign_file.hpp"
#include "chute_client/errors.hpp"
#include "chute_client/protocol.hpp"
#include "chute_eventlog/event_log.hpp"
#include "chute_io/checkpoint.hpp"
#include "chute_io/errors.hpp"
#include "chute_scenefile/scene_file.hpp"
#include "chute_scenejson/scene_error.hpp"
#include "chuted/request_check.hpp"
#include "test_server_util.hpp"

// Under AddressSanitizer this binary unwinds every allocation in full: the
// corrupted checkpoints leak inside HDF5, whose frames have no frame
// pointers, and tests/sanitizers/lsan.supp matches those leaks by a frame
// deep in HDF5 (H5C_protect). tests/sanitize.sh leaves the fast unwinder
// on for every other binary: with the full one on every allocation, the
// server's thread spent its time unwinding and a subscription flood kept
// a reader from getting any trace for 120 s (RELIABILITY.md).
#if defined(__has_feature)
#if __has_feature(address_sanitizer)
extern "C" const char* __asan_default_options() { return "fast_unwind_on_malloc=0"; }
#endif
#endif

namespace {

long setting(const char* name, long fallback) {
  const char* text = std::getenv(name);
  return text ? std::strtol(text, nullptr, 10) : fallback;
}

const long kIterations = setting("CHUTE_FUZZ_ITERATIONS", 10000);

class Mutator {
 public:
  explicit Mutator(std::uint64_t salt)
      : random_(static_cast<std::uint64_t>(setting("CHUTE_FUZZ_SEED", 1)) * 7919 + salt) {}

  std::string operator()(const std::vector<std::string>& seeds) {
    const int mode = pick(0, 9);
    if (mode == 0) return bytes(pick(0, 300));  // random alone
    std::string s = seeds[static_cast<std::size_t>(pick(0, static_cast<int>(seeds.size()) - 1))];
    for (int edits = pick(1, 8); edits > 0; --edits) {
      const std::size_t at =
          s.empty() ? 0 : static_cast<std::size_t>(pick(0, static_cast<int>(s.size()) - 1));
      switch (pick(0, 5)) {
        case 0:
          if (!s.empty()) s[at] = static_cast<char>(s[at] ^ (1 << pick(0, 7)));  // a bit flipped
          break;
        case 1:
          s.insert(at, bytes(pick(1, 16)));
          break;
        case 2:
          if (!s.empty()) s.erase(at, static_cast<std::size_t>(pick(1, 16)));
          break;
        case 3:
          s.resize(at);  // cut short
          break;
        case 4:  // a number where a number was, made extreme
          s.insert(at, std::vector<std::string>{"1e308", "-1e308", "nan", "inf", "0", "-0", "1e-320",
                                                "99999999999999999999",
                                                "-1"}[static_cast<std::size_t>(pick(0, 8))]);
          break;
        default:  // a piece of the input repeated
          if (!s.empty())
            s.insert(at, s.substr(static_cast<std::size_t>(pick(0, static_cast<int>(s.size()) - 1)), 40));
      }
    }
    return s;
  }

 private:
  int pick(int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(random_); }
  std::string bytes(int n) {
    std::string s(static_cast<std::size_t>(n), '\0');
    for (auto& c : s) c = static_cast<char>(pick(0, 255));
    return s;
  }
  std::mt19937_64 random_;
};

std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

const std::filesystem::path kExamples = std::filesystem::path(CHUTE_SOURCE_DIR) / "examples";

void report(const char* reader, long accepted, long refused) {
  std::cout << "[ fuzz     ] " << reader << ": " << accepted + refused << " inputs, " << accepted
            << " accepted, " << refused << " refused with its own error, 0 crashes or other exceptions\n";
}

// Feeds kIterations inputs made by Mutator(salt) from `seeds` to `read`:
// each must be accepted (read returns; it may assert on what it read) or
// refused with an `Error` (which `check_refusal` may look at further); any
// other exception fails the test. `error_name` is "a SceneError" and so on.
template <class Error, class Read, class CheckRefusal>
void fuzz_reader(const char* reader, const char* error_name, const std::vector<std::string>& seeds,
                 std::uint64_t salt, Read read, CheckRefusal check_refusal) {
  Mutator mutate(salt);
  long accepted = 0, refused = 0;
  for (long i = 0; i < kIterations; ++i) {
    const std::string text = mutate(seeds);
    try {
      read(text);
      if (::testing::Test::HasFatalFailure()) return;
      ++accepted;
    } catch (const Error& e) {
      check_refusal(e);
      if (::testing::Test::HasFatalFailure()) return;
      ++refused;
    } catch (const std::exception& e) {
      FAIL() << "input " << i << ": not " << error_name << ": " << e.what();
    }
  }
  report(reader, accepted, refused);
}

template <class Error, class Read>
void fuzz_reader(const char* reader, const char* error_name, const std::vector<std::string>& seeds,
                 std::uint64_t salt, Read read) {
  fuzz_reader<Error>(reader, error_name, seeds, salt, read, [](const Error&) {});
}

}  // namespace

TEST(Fuzz, RequestFramesAreParsedAndCheckedOrRefused) {
  using namespace chute;
  std::vector<std::string> seeds;
  for (const v1::Request& r : {server_test::start_request(server_test::tiny_scene(), 2.0),
                               server_test::tilt_request("run-1", 21.0)}) {
    seeds.push_back(r.SerializeAsString());
  }
  v1::Request status;
  status.mutable_status()->set_run_id("run-1");
  status.mutable_status()->set_latest(true);
  seeds.push_back(status.SerializeAsString());
  Mutator mutate(1);
  long parsed = 0, refused = 0;
  for (long i = 0; i < kIterations; ++i) {
    const std::string frame = mutate(seeds);
    v1::Request request;
    if (!request.ParseFromString(frame)) {
      ++refused;  // the server answers "does not parse"
      continue;
    }
    scenefile::RunConfig config;
    try {
      if (server::check_request(request, &config))
        ++refused;
      else
        ++parsed;
    } catch (const std::exception& e) {
      FAIL() << "input " << i << ": check_request threw " << e.what();
    }
  }
  report("request frames", parsed, refused);
}

TEST(Fuzz, SceneJsonIsReadOrRefusedWithASceneError) {
  std::vector<std::string> seeds;
  for (const auto& entry : std::filesystem::directory_iterator(kExamples / "scenes"))
    seeds.push_back(read_text(entry.path()));
  ASSERT_FALSE(seeds.empty());
  fuzz_reader<chute::scenefile::SceneError>(
      "scene JSON", "a SceneError", seeds, 2,
      [](const std::string& text) { (void)chute::scenefile::parse_scene_json(text, "fuzz"); });
}

TEST(Fuzz, ProtocolsAreReadOrRefusedWithAProtocolError) {
  std::vector<std::string> seeds;
  for (const auto& entry : std::filesystem::directory_iterator(kExamples / "protocols"))
    seeds.push_back(read_text(entry.path()));
  fuzz_reader<chute::client::ProtocolError>(
      "protocols", "a ProtocolError", seeds, 3,
      [](const std::string& text) { (void)chute::client::parse_protocol(text); });
}

// A campaign file is refused as bad usage (ClientError kUsage, naming path:line).
TEST(Fuzz, CampaignFilesAreReadOrRefusedAsBadUsage) {
  const std::vector<std::string> seeds{read_text(kExamples / "campaigns" / "small.toml")};
  fuzz_reader<chute::client::ClientError>(
      "campaign files", "a CampaignError", seeds, 4,
      [](const std::string& text) { (void)chute::client::parse_campaign(text, "fuzz.toml"); },
      [](const chute::client::ClientError& e) { ASSERT_EQ(e.code(), chute::client::kUsage) << e.what(); });
}

TEST(Fuzz, EventLogsAreReadOrRefusedWithAnEventLogError) {
  using namespace chute;
  const auto dir = server_test::temp_dir("fuzz-events");
  const auto path = dir / "events.log";
  {
    eventlog::EventLogWriter writer(path.string());
    for (int k = 0; k < 5; ++k) {
      v1::EventRecord record;
      *record.mutable_command() = server_test::tilt_request("run-1", 20.0 + k);
      record.set_step(1000 * k);
      writer.append(record);
    }
  }
  const std::vector<std::string> seeds{read_text(path)};
  fuzz_reader<eventlog::EventLogError>(
      "event logs", "an EventLogError", seeds, 5, [&](const std::string& bytes) {
        {
          std::ofstream out(path, std::ios::binary | std::ios::trunc);
          out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
        }
        const eventlog::EventLog log = eventlog::read_event_log(path.string());
        ASSERT_LE(log.valid_bytes, log.file_bytes);  // accepted possibly with a damaged tail, reported
      });
  std::filesystem::remove_all(dir);
}

// The corrupted checkpoints that libFuzzer found (tests/fuzz.sh,
// RELIABILITY.md): each made HDF5 leak, overrun a buffer or ask for
// gigabytes under AddressSanitizer. Read with the system's allocator, each is
// refused with chute_io's Error naming the file.
TEST(FuzzRegressions, CorruptedCheckpointsAreRefusedNamingTheFile) {
  const auto dir =
      std::filesystem::path(CHUTE_SOURCE_DIR) / "tests" / "fuzz" / "regressions" / "fuzz_checkpoint";
  int replayed = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    const std::string path = entry.path().string();
    try {
      (void)chute_io::read_checkpoint(path);
      ADD_FAILURE() << path << ": read as a checkpoint";
    } catch (const chute_io::Error& e) {
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    }
    ++replayed;
  }
  EXPECT_GE(replayed, 5);
}
