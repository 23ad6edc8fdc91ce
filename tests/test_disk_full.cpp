// The real chuted with its run directory on a disk that fills up (a small
// tmpfs this test mounts; skipped with a message where it cannot), and with
// a write failure injected where no mount is needed. A failed checkpoint
// never fails the run: the previous one stays valid, the run warns (status
// and stream) and tries again at the next interval; nothing acknowledged is
// lost; SIGTERM on a full disk exits cleanly; a restart lists and resumes
// the run; a StartRun that cannot be written leaves no directory behind.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/mount.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <iostream>
#include <optional>
#include <thread>

#include "chute_io/checkpoint.hpp"
#include "chuted/run_dir.hpp"
#include "test_server_util.hpp"

using namespace server_test;

namespace {

std::int64_t checkpoint_step(const std::filesystem::path& p) {
  try {
    return chute_io::read_checkpoint(p.string()).state.step;
  } catch (const std::exception&) {
    return -1;
  }
}

v1::RunInfo status_of(Client& client, const std::string& run, std::uint64_t id) {
  v1::Request r;
  r.mutable_status()->set_run_id(run);
  const v1::Reply reply = client.request(r, id);
  return reply.runs_size() == 1 ? reply.runs(0) : v1::RunInfo{};
}

// Fills the file system that holds `file` to the last byte.
void fill(const std::filesystem::path& file) {
  std::ofstream out(file, std::ios::binary);
  const std::string block(64 * 1024, 'x');
  while (out.write(block.data(), static_cast<std::streamsize>(block.size()))) {
  }
  out.close();
  std::ofstream small(file.string() + ".tail", std::ios::binary);  // the last partial block
  for (int i = 0; i < 64 * 1024 && small.put('x'); ++i) {
  }
}

class SmallDisk : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = temp_dir("chuted-small-disk");
    if (::mount("tmpfs", dir_.c_str(), "tmpfs", 0, "size=3m") != 0) {
      const std::string why = std::strerror(errno);
      std::filesystem::remove_all(dir_);
      GTEST_SKIP() << "cannot mount a 3 MB tmpfs here (" << why
                   << "; it needs root): the full-disk case is not tested, the injected failure still is";
    }
    mounted_ = true;
  }
  void TearDown() override {
    if (mounted_) ::umount2(dir_.c_str(), MNT_DETACH);
    std::filesystem::remove_all(dir_);
  }
  std::filesystem::path dir_;
  bool mounted_ = false;
};

}  // namespace

TEST_F(SmallDisk, AFullDiskLosesNothingAndARestartResumes) {
  zmq::context_t ctx;
  const auto [commands, stream] = free_endpoints();
  const auto runs = dir_ / "runs";
  const auto filler = dir_ / "filler";
  std::int64_t valid = -1;
  bool tilt_acknowledged = false;
  const auto log = temp_dir("chuted-small-disk-log") / "chuted.log";  // off the full disk
  {
    Chuted server(commands, stream, runs.string(), {}, CHUTED_PATH, log.string());
    Subscriber sub(ctx, stream, "run-1/status");
    Client client(ctx, commands);
    std::this_thread::sleep_for(200ms);
    v1::Scene scene = tiny_scene();
    scene.set_checkpoint_interval(500);
    ASSERT_TRUE(client.request(start_request(scene), 1).ok());
    const auto checkpoint = runs / "run-1" / "checkpoint.h5";
    ASSERT_TRUE(eventually([&] { return checkpoint_step(checkpoint) > 0; }, 120000ms));

    // Filled again until a checkpoint fails: filled while a checkpoint is
    // being written, the disk gets that checkpoint's size back when it
    // replaces the previous one, and the next one fits.
    std::optional<Received> warned;
    for (int k = 0; k < 30 && !warned; ++k) {
      fill(filler.string() + std::to_string(k));
      warned = sub.wait_for(
          [](const Received& r) { return r.message.status().event() == v1::RunStatus::WARNING; }, 2000ms);
    }
    ASSERT_TRUE(warned) << "no warning on the stream with the disk full";
    EXPECT_NE(warned->message.status().reason().find("could not be written"), std::string::npos)
        << warned->message.status().reason();
    const v1::RunInfo info = status_of(client, "run-1", 2);
    EXPECT_EQ(info.phase(), v1::RUN_PHASE_RUNNING) << "a failed checkpoint must not end the run";
    EXPECT_FALSE(info.warning().empty());
    EXPECT_FALSE(std::filesystem::exists(runs / "run-1" / "finished"));
    valid = checkpoint_step(checkpoint);
    EXPECT_GT(valid, 0) << "the previous checkpoint is no longer readable";

    // A new run cannot be written: refused before anything is written (its
    // checkpoints would not fit), and nothing of it stays.
    const v1::Reply refused = client.request(start_request(tiny_scene()), 3);
    EXPECT_FALSE(refused.ok());
    EXPECT_NE(refused.error().reason().find("the run directory has"), std::string::npos)
        << refused.error().reason();
    for (const auto& entry : std::filesystem::directory_iterator(runs))
      EXPECT_EQ(entry.path().filename().string().rfind("run-2", 0), std::string::npos)
          << "a half-made run: " << entry.path();

    // A command is either logged and acknowledged, or refused (and then the
    // run pauses and says so): never acknowledged and lost.
    const v1::Reply tilted = client.request(tilt_request("run-1", 20.0), 4);
    tilt_acknowledged = tilted.ok();
    if (!tilted.ok()) {
      EXPECT_NE(tilted.error().reason().find("could not log"), std::string::npos) << tilted.error().reason();
      EXPECT_TRUE(
          eventually([&] { return status_of(client, "run-1", 5).phase() == v1::RUN_PHASE_PAUSED; }, 10000ms));
    }

    const int exit_status = server.kill(SIGTERM);
    EXPECT_TRUE(WIFEXITED(exit_status) && WEXITSTATUS(exit_status) == 0)
        << "SIGTERM on a full disk: "
        << (WIFSIGNALED(exit_status) ? strsignal(WTERMSIG(exit_status)) : "exit") << " "
        << (WIFEXITED(exit_status) ? WEXITSTATUS(exit_status) : -1);
    EXPECT_FALSE(std::filesystem::exists(runs / "run-1" / "finished"));
    std::ifstream in(log);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_EQ(text.find("infinite loop"), std::string::npos) << "HDF5's teardown after the failed writes:\n"
                                                             << text;
    EXPECT_NE(text.find("a restart resumes it from its previous checkpoint"), std::string::npos) << text;
    std::filesystem::remove_all(log.parent_path());
    std::cout << "[ disk     ] full: checkpoint of step " << valid << " kept; the tilt was "
              << (tilt_acknowledged ? "logged and acknowledged" : "refused and the run paused") << "\n";
  }
  for (int k = 0; k < 30; ++k) {
    std::filesystem::remove(filler.string() + std::to_string(k));
    std::filesystem::remove(filler.string() + std::to_string(k) + ".tail");
  }
  {
    Chuted server(commands, stream, runs.string());
    Client client(ctx, commands);
    ASSERT_TRUE(eventually(
        [&] {
          const v1::RunInfo i = status_of(client, "run-1", 10);
          return i.phase() == v1::RUN_PHASE_RUNNING && i.step() > valid;
        },
        120000ms))
        << "the run is not listed and resumed after the restart";
    if (tilt_acknowledged) {  // what was acknowledged is in the log, and so in the resumed run
      EXPECT_TRUE(eventually([&] { return status_of(client, "run-1", 11).tilt_deg() == 20.0; }, 60000ms));
    }
    // With space again, the next checkpoint is written and no warning stands.
    EXPECT_TRUE(eventually([&] { return status_of(client, "run-1", 12).warning().empty(); }, 60000ms));
  }
}

// A real chuted on a folder of its own, a subscriber to run-1's statuses
// and a command client, for the injected failures.
class InjectedWriteFailure : public ::testing::Test {
 protected:
  InjectedWriteFailure()
      : dir(temp_dir("chuted-injected")),
        endpoints(free_endpoints()),
        server(endpoints.first, endpoints.second, dir.string(), {}, CHUTED_PATH, server_log()),
        sub(ctx, endpoints.second, "run-1/status"),
        client(ctx, endpoints.first) {
    std::this_thread::sleep_for(200ms);  // let the subscription arrive
  }
  ~InjectedWriteFailure() override {
    if (HasFailure()) std::cerr << "chuted's log:\n" << chute::server::read_file(server_log());
    std::filesystem::remove_all(dir);
  }
  // chuted's stderr is a file, so that a file-size limit set on chuted
  // also makes its log unwritable: a log that cannot be written must not
  // take the server down (it did: fmt::print threw from the run thread).
  std::string server_log() const { return (dir / "chuted.log").string(); }

  void expect_clean_exit_on_sigterm() {
    const int exit_status = server.kill(SIGTERM);
    EXPECT_TRUE(WIFEXITED(exit_status) && WEXITSTATUS(exit_status) == 0);
  }

  zmq::context_t ctx;
  std::filesystem::path dir;
  std::pair<std::string, std::string> endpoints;
  Chuted server;
  Subscriber sub;
  Client client;
};

// No mount needed: a directory where the checkpoint's temporary file goes
// makes every periodic checkpoint fail until it is removed.
TEST_F(InjectedWriteFailure, AFailedCheckpointWarnsAndTheNextOneClearsIt) {
  v1::Scene scene = tiny_scene();
  scene.set_checkpoint_interval(500);
  ASSERT_TRUE(client.request(start_request(scene), 1).ok());
  const auto checkpoint = dir / "run-1" / "checkpoint.h5";
  ASSERT_TRUE(eventually([&] { return checkpoint_step(checkpoint) > 0; }, 120000ms));
  const auto blocker = dir / "run-1" / "checkpoint.h5.tmp";
  // Retried: a checkpoint being written holds that name for a moment.
  ASSERT_TRUE(eventually(
      [&] {
        std::error_code busy;
        std::filesystem::create_directories(blocker / "in-the-way", busy);
        return !busy;
      },
      10000ms));
  const auto warned = sub.wait_for(
      [](const Received& r) { return r.message.status().event() == v1::RunStatus::WARNING; }, 60000ms);
  ASSERT_TRUE(warned);
  const std::int64_t kept = checkpoint_step(checkpoint);
  EXPECT_GT(kept, 0);
  EXPECT_EQ(status_of(client, "run-1", 2).phase(), v1::RUN_PHASE_RUNNING);
  // A Checkpoint command is refused with the reason; the run goes on.
  v1::Request ask;
  ask.mutable_checkpoint()->set_run_id("run-1");
  const v1::Reply asked = client.request(ask, 3);
  EXPECT_FALSE(asked.ok());
  EXPECT_NE(asked.error().reason().find("could not be written"), std::string::npos) << asked.error().reason();
  std::filesystem::remove_all(blocker);
  EXPECT_TRUE(sub.wait_for(
      [](const Received& r) { return r.message.status().event() == v1::RunStatus::CLEARED; }, 60000ms));
  EXPECT_TRUE(status_of(client, "run-1", 4).warning().empty());
  EXPECT_GT(checkpoint_step(checkpoint), kept);
  expect_clean_exit_on_sigterm();
}

// A file-size limit set on the running server (prlimit) makes every write
// past it fail, the event log's appends included: a command that cannot be
// logged is refused, the run pauses and says so, and once the limit is
// lifted a Resume is logged and the run goes on, with the refused command
// absent from the log and everything acknowledged present.
TEST_F(InjectedWriteFailure, AnEventLogThatCannotBeWrittenPausesTheRunUntilACommandIsLogged) {
  ASSERT_TRUE(client.request(start_request(tiny_scene()), 1).ok());
  ASSERT_TRUE(
      eventually([&] { return status_of(client, "run-1", 2).phase() == v1::RUN_PHASE_RUNNING; }, 120000ms));
  ASSERT_TRUE(client.request(tilt_request("run-1", 21.0), 3).ok());  // logged: it must survive
  const auto events = dir / "run-1" / "events.log";
  ASSERT_TRUE(std::filesystem::exists(events));
  const rlimit limit{std::filesystem::file_size(events), RLIM_INFINITY};
  ASSERT_EQ(::prlimit(server.pid(), RLIMIT_FSIZE, &limit, nullptr), 0) << std::strerror(errno);

  const v1::Reply refused = client.request(tilt_request("run-1", 25.0), 4);
  EXPECT_FALSE(refused.ok());
  EXPECT_NE(refused.error().reason().find("could not log"), std::string::npos) << refused.error().reason();
  EXPECT_TRUE(
      eventually([&] { return status_of(client, "run-1", 5).phase() == v1::RUN_PHASE_PAUSED; }, 10000ms));
  const v1::RunInfo paused = status_of(client, "run-1", 6);
  EXPECT_EQ(paused.phase(), v1::RUN_PHASE_PAUSED) << paused.DebugString();
  EXPECT_NE(paused.warning().find("event log cannot be written"), std::string::npos) << paused.warning();
  const std::int64_t step = paused.step();
  std::this_thread::sleep_for(500ms);
  const v1::RunInfo later = status_of(client, "run-1", 7);
  EXPECT_EQ(later.step(), step) << "a run that cannot log commands must not go on: " << later.DebugString();

  const rlimit lifted{RLIM_INFINITY, RLIM_INFINITY};
  ASSERT_EQ(::prlimit(server.pid(), RLIMIT_FSIZE, &lifted, nullptr), 0);
  v1::Request resume;
  resume.mutable_resume()->set_run_id("run-1");
  const v1::Reply resumed = client.request(resume, 8);
  EXPECT_TRUE(resumed.ok()) << resumed.error().reason();
  v1::RunInfo going;
  EXPECT_TRUE(eventually(
      [&] {
        going = status_of(client, "run-1", 9);
        return going.phase() == v1::RUN_PHASE_RUNNING && going.step() > step && going.warning().empty();
      },
      30000ms))
      << going.DebugString();
  EXPECT_EQ(status_of(client, "run-1", 10).tilt_deg(), 21.0);  // the refused 25 deg never applied
  expect_clean_exit_on_sigterm();
}

// A run that reaches its end when its final state cannot be written is not
// marked ended: it says why, tries again, and ends once it can.
TEST_F(InjectedWriteFailure, ARunIsMarkedEndedOnlyOnceItsFinalStateIsWritten) {
  v1::Request start = start_request(tiny_scene(), 0.5);
  start.mutable_start_run()->set_hold_at_start(true);
  ASSERT_TRUE(client.request(start, 1).ok());
  ASSERT_TRUE(eventually([&] { return status_of(client, "run-1", 2).held(); }, 120000ms));
  const rlimit limit{4096, RLIM_INFINITY};  // no checkpoint fits
  ASSERT_EQ(::prlimit(server.pid(), RLIMIT_FSIZE, &limit, nullptr), 0) << std::strerror(errno);
  v1::Request go;
  go.mutable_hold()->set_run_id("run-1");
  ASSERT_TRUE(client.request(go, 3).ok());
  const auto warned = sub.wait_for(
      [](const Received& r) {
        return r.message.status().event() == v1::RunStatus::WARNING &&
               r.message.status().reason().find("not marked ended") != std::string::npos;
      },
      60000ms);
  ASSERT_TRUE(warned);
  EXPECT_EQ(status_of(client, "run-1", 4).phase(), v1::RUN_PHASE_RUNNING);
  EXPECT_FALSE(std::filesystem::exists(dir / "run-1" / "finished"));
  const rlimit lifted{RLIM_INFINITY, RLIM_INFINITY};
  ASSERT_EQ(::prlimit(server.pid(), RLIMIT_FSIZE, &lifted, nullptr), 0);
  EXPECT_TRUE(sub.wait_for(
      [](const Received& r) { return r.message.status().event() == v1::RunStatus::FINISHED; }, 30000ms));
  EXPECT_TRUE(std::filesystem::exists(dir / "run-1" / "finished"));
  EXPECT_TRUE(std::filesystem::exists(dir / "run-1" / "final.h5"));
  EXPECT_TRUE(status_of(client, "run-1", 5).warning().empty());
  expect_clean_exit_on_sigterm();
}

// A StartRun whose folder cannot be put in place (a file holds its name) is
// refused with the reason, and leaves nothing of itself; the next one is
// made. (On a full disk the admission estimate refuses it before any write:
// SmallDisk above.)
TEST_F(InjectedWriteFailure, AStartRunThatCannotBeWrittenIsRefusedAndLeavesNothing) {
  ASSERT_TRUE(client.request(start_request(tiny_scene()), 1).ok());
  const auto blocker = dir / "run-2";
  std::ofstream(blocker) << "not a run";
  const v1::Reply refused = client.request(start_request(tiny_scene()), 2);
  EXPECT_FALSE(refused.ok());
  EXPECT_NE(refused.error().reason().find("cannot create the run"), std::string::npos)
      << refused.error().reason();
  EXPECT_TRUE(std::filesystem::is_regular_file(blocker));
  for (const auto& entry : std::filesystem::directory_iterator(dir))
    EXPECT_EQ(entry.path().filename().string().find(".making"), std::string::npos)
        << "a half-made run: " << entry.path();
  std::filesystem::remove(blocker);
  const v1::Reply made = client.request(start_request(tiny_scene()), 3);
  ASSERT_TRUE(made.ok()) << made.error().reason();
  EXPECT_TRUE(std::filesystem::exists(dir / made.runs(0).run_id() / "events.log"));
  expect_clean_exit_on_sigterm();
}
