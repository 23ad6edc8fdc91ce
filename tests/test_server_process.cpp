// The real chuted as a child process on loopback: a kill -9 in the middle
// of a run, a restart on the same run directory, and a final state bit for
// bit the one of a run never interrupted (computed here with the engine).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <thread>

#include "chute/scene.hpp"
#include "chute_io/checkpoint.hpp"
#include "chute_scenefile/run_config.hpp"
#include "test_server_util.hpp"
#include "test_util.hpp"

using namespace server_test;

namespace {

std::int64_t checkpoint_step(const std::filesystem::path& p) {
  if (!std::filesystem::exists(p)) return -1;
  try {
    return chute_io::read_checkpoint(p.string()).state.step;
  } catch (const std::exception&) {
    return -1;
  }
}

}  // namespace

TEST(ServerProcess, KillNineThenRestartFinishesBitForBitAsAnUninterruptedRun) {
  zmq::context_t ctx;
  const auto dir = temp_dir("chuted-process");
  const auto [commands, stream] = free_endpoints();
  const double run_time = 1.5;  // tau: 15000 steps
  v1::Scene scene = tiny_scene();
  scene.set_checkpoint_interval(1000);
  std::int64_t tilt_step = -1, second_step = -1;
  {
    Chuted server(commands, stream, dir.string());
    Subscriber sub(ctx, stream, "run-1/");
    Client client(ctx, commands);
    const v1::Reply started = client.request(start_request(scene, run_time), 1);
    ASSERT_TRUE(started.ok()) << started.error().reason();
    ASSERT_EQ(started.runs(0).run_id(), "run-1");
    ASSERT_TRUE(sub.wait_for([](const Received& r) { return r.topic == "run-1/trace"; }));
    const v1::Reply tilted = client.request(tilt_request("run-1", 19.0), 2);
    ASSERT_TRUE(tilted.ok()) << tilted.error().reason();
    tilt_step = tilted.effective_step();
    ASSERT_TRUE(
        eventually([&] { return checkpoint_step(dir / "run-1" / "checkpoint.h5") > tilt_step; }, 60000ms));
    // Then pause and tilt again (logged after that checkpoint, so a restart
    // replays them), and kill the server while the run is paused.
    v1::Request pause;
    pause.mutable_pause()->set_run_id("run-1");
    const v1::Reply paused = client.request(pause, 3);
    ASSERT_TRUE(paused.ok());
    const v1::Reply again = client.request(tilt_request("run-1", 21.0), 4);
    ASSERT_TRUE(again.ok());
    second_step = again.effective_step();
    EXPECT_EQ(second_step, paused.effective_step());
    server.kill(SIGKILL);
    ASSERT_FALSE(std::filesystem::exists(dir / "run-1" / "finished")) << "the run ended before the kill";
  }
  const std::int64_t killed_at = checkpoint_step(dir / "run-1" / "checkpoint.h5");
  {
    Chuted server(commands, stream, dir.string());
    // The run comes back paused, at the step it was paused at.
    Client client(ctx, commands);
    v1::Request status;
    status.mutable_status()->set_run_id("run-1");
    ASSERT_TRUE(eventually([&] { return client.request(status, 5).runs(0).phase() == v1::RUN_PHASE_PAUSED; },
                           60000ms));
    std::this_thread::sleep_for(200ms);
    EXPECT_EQ(client.request(status, 6).runs(0).step(), second_step);
    v1::Request resume;
    resume.mutable_resume()->set_run_id("run-1");
    const v1::Reply resumed = client.request(resume, 7);
    ASSERT_TRUE(resumed.ok());
    EXPECT_EQ(resumed.effective_step(), second_step);
    ASSERT_TRUE(eventually([&] { return std::filesystem::exists(dir / "run-1" / "finished"); }, 120000ms));
    // New runs continue the numbering.
    const v1::Reply next = client.request(start_request(tiny_scene()), 8);
    ASSERT_TRUE(next.ok());
    EXPECT_EQ(next.runs(0).run_id(), "run-2");
    v1::Request shutdown;
    shutdown.mutable_shutdown();
    EXPECT_TRUE(client.request(shutdown, 9).ok());
    const int exit_status = server.wait();
    EXPECT_TRUE(WIFEXITED(exit_status) && WEXITSTATUS(exit_status) == 0);
  }
  const auto final_state = chute_io::read_checkpoint((dir / "run-1" / "final.h5").string());
  const auto config = chute::scenefile::to_run_config(scene);
  chute::Simulation reference = chute::build_scene(config.scene);
  reference.run(tilt_step);
  reference.set_tilt_deg(19.0);
  const std::int64_t end = std::llround(run_time / config.scene.engine.time_step);
  ASSERT_GE(second_step, tilt_step);
  reference.run(second_step - tilt_step);
  reference.set_tilt_deg(21.0);
  reference.run(end - second_step);
  EXPECT_EQ(final_state.state.step, end);
  EXPECT_EQ(final_state.state.tilt_deg, 21.0);
  chute::testing::expect_same_by_id(final_state.state.particles, reference.particles());
  RecordProperty("killed_after_checkpoint", std::to_string(killed_at));
  // The unfinished run-2 was checkpointed by Shutdown and is left to resume.
  EXPECT_TRUE(std::filesystem::exists(dir / "run-2" / "events.log"));
  EXPECT_FALSE(std::filesystem::exists(dir / "run-2" / "finished"));
  std::filesystem::remove_all(dir);
}

TEST(ServerProcess, SigtermCheckpointsAndARestartResumes) {
  zmq::context_t ctx;
  const auto dir = temp_dir("chuted-sigterm");
  const auto [commands, stream] = free_endpoints();
  std::int64_t saved = -1;
  {
    Chuted server(commands, stream, dir.string());
    Subscriber sub(ctx, stream, "");
    Client client(ctx, commands);
    ASSERT_TRUE(client.request(start_request(tiny_scene()), 1).ok());
    ASSERT_TRUE(sub.wait_for([](const Received& r) { return r.topic == "run-1/trace"; }));
    const int exit_status = server.kill(SIGTERM);
    EXPECT_TRUE(WIFEXITED(exit_status) && WEXITSTATUS(exit_status) == 0);
    saved = checkpoint_step(dir / "run-1" / "checkpoint.h5");
    EXPECT_GT(saved, 0);
    EXPECT_FALSE(std::filesystem::exists(dir / "run-1" / "finished"));
  }
  {
    Chuted server(commands, stream, dir.string());
    Client client(ctx, commands);
    v1::Request status;
    status.mutable_status();
    ASSERT_TRUE(eventually(
        [&] {
          const v1::Reply r = client.request(status, 2);
          return r.runs_size() == 1 && r.runs(0).phase() == v1::RUN_PHASE_RUNNING && r.runs(0).step() > saved;
        },
        60000ms));
  }
  std::filesystem::remove_all(dir);
}
