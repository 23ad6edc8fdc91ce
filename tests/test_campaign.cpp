// A campaign over two real servers that survives a killed client and a
// killed server: run again, it completes every point exactly once.
#include <google/protobuf/util/json_util.h>
#include <gtest/gtest.h>
#include <hdf5.h>

#include <fstream>
#include <set>
#include <sstream>

#include "chute/v1/campaign.pb.h"
#include "test_child.hpp"
#include "test_h5_read.hpp"
#include "test_server_util.hpp"

using namespace server_test;

namespace {

// The defaults' scene of both campaigns: 300 particles, a short preparation.
const std::string kTinyScene = R"([defaults.scene]
preset = "standard"
pile_count = 300
length_x = 8.0
length_y = 6.0
base = "MONOLAYER"
preparation = { settle_time = 0.5, relax_time = 0.1 }
)";

// Five tiny points: one that others fork from, a grid of two, two forks.
std::string campaign_text(const std::string& output) {
  return R"([campaign]
name = "resume-test"
output = ")" +
         output + R"("

[defaults]
protocol = """
run 0.6 tau
tilt 20
run 0.6 tau
stop
"""

)" + kTinyScene +
         R"(profile = { window = 500, every = 50 }
checkpoint_interval = 2000

[[point]]
name = "source"
protocol = "run 0.5 tau\ncheckpoint\nstop"

[[grid]]
name = "g{tilt_deg}"
vary = { tilt_deg = [22, 26] }

[[grid]]
name = "fork{tilt_deg}"
from = "source"
vary = { tilt_deg = [18, 19] }
)";
}

v1::CampaignState read_state(const std::filesystem::path& path) {
  v1::CampaignState state;
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  (void)google::protobuf::util::JsonStringToMessage(text.str(), &state);
  return state;
}

std::size_t run_dirs(const std::filesystem::path& dir) {
  std::size_t n = 0;
  if (!std::filesystem::exists(dir)) return 0;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    if (e.is_directory() && e.path().filename().string().rfind("run-", 0) == 0) ++n;
  return n;
}

// Two ports p, p + 1 free for a server's commands and stream.
std::string free_pair() { return std::to_string(free_port_pair()); }

TEST(Campaign, SurvivesAKilledClientAndAKilledServerAndRunsEveryPointOnce) {
  const auto dir = temp_dir("chute-campaign");
  const std::string output = (dir / "out").string();
  const std::string file = (dir / "resume.toml").string();
  std::ofstream(file) << campaign_text(output);
  const std::string port_a = free_pair(), port_b = free_pair();
  ASSERT_NE(port_a, port_b);
  const auto ep = [](const std::string& port, int offset) {
    return "tcp://127.0.0.1:" + std::to_string(std::stoi(port) + offset);
  };
  const auto runs_a = dir / "runs-a", runs_b = dir / "runs-b";
  std::optional<Chuted> a, b;
  a.emplace(ep(port_a, 0), ep(port_a, 1), runs_a.string(), std::vector<std::string>{"--max-runs", "1"});
  b.emplace(ep(port_b, 0), ep(port_b, 1), runs_b.string(), std::vector<std::string>{"--max-runs", "1"});
  const std::vector<std::string> client = {CHUTECTL_PATH,
                                           "--quiet",
                                           "campaign",
                                           "run",
                                           file,
                                           "--servers",
                                           "127.0.0.1:" + port_a + ",127.0.0.1:" + port_b,
                                           "--patience",
                                           "120"};
  const auto state_file = std::filesystem::path(output) / "campaign-state.json";

  // Kill the client once a point is done and another is half way.
  {
    Child first(client, false);
    std::optional<int> exited;
    const bool midway = eventually(
        [&] {
          if (!exited) exited = first.wait_for(0ms);
          if (exited) return true;
          const v1::CampaignState s = read_state(state_file);
          int done = 0, halfway = 0;
          for (const auto& p : s.points()) {
            done += p.status() == v1::CampaignPointState::DONE;
            halfway += p.status() == v1::CampaignPointState::RUNNING && p.next_step() >= 3;
          }
          return done >= 1 && halfway >= 1;
        },
        120000ms);
    ASSERT_TRUE(midway) << "the campaign never got half way";
    ASSERT_FALSE(exited.has_value()) << "the client ended before it was killed, with " << *exited;
  }  // Child's destructor: SIGKILL
  // Then a server, killed and started again on the same run directory.
  a->kill(SIGKILL);
  a.emplace(ep(port_a, 0), ep(port_a, 1), runs_a.string(), std::vector<std::string>{"--max-runs", "1"});

  Child second(client, false);
  const auto status = second.wait_for(300000ms);
  ASSERT_TRUE(status.has_value()) << "the continued campaign did not end";
  EXPECT_TRUE(exited_zero(*status)) << "campaign run exited with " << *status;

  const v1::CampaignState s = read_state(state_file);
  ASSERT_EQ(s.points_size(), 5);
  std::set<std::string> runs;
  for (const auto& p : s.points()) {
    EXPECT_EQ(p.status(), v1::CampaignPointState::DONE) << p.name() << ": " << p.reason();
    runs.insert(p.commands() + " " + p.run_id());
    // The recording holds the whole run: trace steps rise without repeats,
    // and the stop was applied.
    const auto steps = read_int64(p.recording(), "/traces/step");
    ASSERT_FALSE(steps.empty()) << p.name();
    EXPECT_TRUE(std::adjacent_find(steps.begin(), steps.end(), std::greater_equal<>()) == steps.end())
        << p.name() << ": trace steps repeat or go back";
    EXPECT_FALSE(read_int64(p.recording(), "/commands/applied_step").empty()) << p.name();
  }
  EXPECT_EQ(runs.size(), 5u) << "two points share a run";
  // No point ran twice: one run directory per point over both servers.
  EXPECT_EQ(run_dirs(runs_a) + run_dirs(runs_b), 5u);
  // Forks went where their source ran.
  for (const auto& p : s.points())
    if (p.name().rfind("fork", 0) == 0) {
      EXPECT_EQ(p.commands(), s.points(0).commands()) << p.name();
    }
  std::filesystem::remove_all(dir);
}

TEST(Campaign, CtrlCStopsTheClientAtOnceAndARerunFinishes) {
  const auto dir = temp_dir("chute-campaign-sigint");
  const std::string output = (dir / "out").string();
  const std::string file = (dir / "sigint.toml").string();
  std::ofstream(file) << campaign_text(output);
  const std::string port = free_pair();
  const auto ep = [&](int offset) { return "tcp://127.0.0.1:" + std::to_string(std::stoi(port) + offset); };
  Chuted server(ep(0), ep(1), (dir / "runs").string(), {"--max-runs", "1"});
  const std::vector<std::string> client = {CHUTECTL_PATH, "--quiet",   "campaign",         "run",
                                           file,          "--servers", "127.0.0.1:" + port};
  {
    // Interrupted while the forks still wait for their source.
    Child first(client, false);
    ASSERT_TRUE(eventually(
        [&] {
          const v1::CampaignState s = read_state(std::filesystem::path(output) / "campaign-state.json");
          for (const auto& p : s.points())
            if (p.status() == v1::CampaignPointState::RUNNING && p.next_step() >= 1) return true;
          return false;
        },
        60000ms));
    first.send(SIGINT);
    const auto status = first.wait_for(10000ms);
    ASSERT_TRUE(status.has_value()) << "Ctrl-C did not stop the campaign client within 10 s";
    EXPECT_TRUE(exited_zero(*status)) << *status;
  }
  Child second(client, false);
  const auto status = second.wait_for(120000ms);
  ASSERT_TRUE(status.has_value()) << "the continued campaign did not end";
  EXPECT_TRUE(exited_zero(*status)) << *status;
  const v1::CampaignState s = read_state(std::filesystem::path(output) / "campaign-state.json");
  ASSERT_EQ(s.points_size(), 5);
  for (const auto& p : s.points())
    EXPECT_EQ(p.status(), v1::CampaignPointState::DONE) << p.name() << ": " << p.reason();
  EXPECT_EQ(run_dirs(dir / "runs"), 5u);
  std::filesystem::remove_all(dir);
}

TEST(Campaign, AFailedPointIsReportedAndTheOthersGoOn) {
  const auto dir = temp_dir("chute-campaign-fail");
  const std::string output = (dir / "out").string();
  const std::string file = (dir / "fail.toml").string();
  // The server refuses the tilt of 95 degrees; the file's fields are right.
  std::ofstream(file) << R"([campaign]
name = "fail-test"
output = ")" << output << R"("

)" << kTinyScene << R"(
[[grid]]
name = "t{tilt_deg}"
vary = { tilt_deg = [24, 95] }
protocol = """
run 0.2 tau
stop
"""
)";
  const std::string port = free_pair();
  const auto ep = [&](int offset) { return "tcp://127.0.0.1:" + std::to_string(std::stoi(port) + offset); };
  Chuted server(ep(0), ep(1), (dir / "runs").string());
  Child run({CHUTECTL_PATH, "--quiet", "campaign", "run", file, "--servers", "127.0.0.1:" + port}, false);
  const auto status = run.wait_for(120000ms);
  ASSERT_TRUE(status.has_value()) << "the campaign did not end";
  EXPECT_TRUE(WIFEXITED(*status) && WEXITSTATUS(*status) == 4) << "expected exit 4, got " << *status;
  const v1::CampaignState s = read_state(std::filesystem::path(output) / "campaign-state.json");
  ASSERT_EQ(s.points_size(), 2);
  EXPECT_EQ(s.points(0).status(), v1::CampaignPointState::DONE);
  EXPECT_EQ(s.points(1).status(), v1::CampaignPointState::FAILED);
  EXPECT_NE(s.points(1).reason().find("tilt_deg"), std::string::npos) << s.points(1).reason();

  Child report({CHUTECTL_PATH, "campaign", "status", file}, true);
  EXPECT_TRUE(WIFEXITED(report.finish()));
  EXPECT_NE(report.out.find("1 done"), std::string::npos) << report.out;
  EXPECT_NE(report.out.find("1 failed"), std::string::npos) << report.out;
  EXPECT_NE(report.out.find("nothing left to run"), std::string::npos) << report.out;
  // Run again: nothing runs twice, the failed point stays failed.
  Child again({CHUTECTL_PATH, "--quiet", "campaign", "run", file, "--servers", "127.0.0.1:" + port}, false);
  const auto again_status = again.wait_for(60000ms);
  ASSERT_TRUE(again_status.has_value());
  EXPECT_EQ(run_dirs(dir / "runs"), 1u);
  std::filesystem::remove_all(dir);
}

// A point that starts from a state file (from_state, a path relative to
// its campaign file) gives the bits of a fork of the run that wrote it.
TEST(Campaign, APointFromAStateFileGivesTheBitsOfAForkOfItsSource) {
  const auto dir = temp_dir("chute-campaign-state");
  const std::string port = free_pair();
  const auto ep = [&](int offset) { return "tcp://127.0.0.1:" + std::to_string(std::stoi(port) + offset); };
  const auto runs = dir / "runs";
  Chuted server(ep(0), ep(1), runs.string(), {"--max-runs", "1"});
  const auto run_campaign = [&](const std::string& file) {
    Child run({CHUTECTL_PATH, "--quiet", "campaign", "run", file, "--servers", "127.0.0.1:" + port}, false);
    const auto status = run.wait_for(120000ms);
    return status.has_value() && exited_zero(*status);
  };
  const std::string fork_protocol = R"(
scene = { tilt_deg = 18 }
protocol = """
run 0.4 tau
stop
"""
)";
  std::ofstream(dir / "first.toml") << "[campaign]\nname = \"first\"\noutput = \"" << (dir / "out1").string()
                                    << "\"\n\n"
                                    << kTinyScene << R"(
[[point]]
name = "source"
protocol = "tilt 24\nrun 0.5 tau\ncheckpoint\nstop"

[[point]]
name = "fork"
from = "source")" << fork_protocol;
  ASSERT_TRUE(run_campaign((dir / "first.toml").string()));
  const v1::CampaignState first = read_state(dir / "out1" / "campaign-state.json");
  ASSERT_EQ(first.points_size(), 2);
  const auto final_state = runs / first.points(0).run_id() / "final.h5";
  ASSERT_TRUE(std::filesystem::exists(final_state)) << final_state;

  std::filesystem::create_directories(dir / "second");
  std::ofstream(dir / "second" / "again.toml")
      << "[campaign]\nname = \"second\"\noutput = \"" << (dir / "out2").string() << R"("

[[point]]
name = "again"
from_state = "../runs/)"
      << first.points(0).run_id() << R"(/final.h5")" << fork_protocol;
  ASSERT_TRUE(run_campaign((dir / "second" / "again.toml").string()));
  const v1::CampaignState second = read_state(dir / "out2" / "campaign-state.json");
  ASSERT_EQ(second.points_size(), 1);
  EXPECT_EQ(second.points(0).status(), v1::CampaignPointState::DONE) << second.points(0).reason();

  const std::string fork = first.points(1).recording(), again = second.points(0).recording();
  const auto steps = read_int64(fork, "/traces/step");
  ASSERT_GT(steps.size(), 10u);
  EXPECT_EQ(read_int64(again, "/traces/step"), steps);
  const auto energy = read_doubles(fork, "/traces/kinetic_energy_per_particle");
  ASSERT_EQ(energy.size(), steps.size());
  EXPECT_GT(energy.back(), 0.0);
  EXPECT_EQ(read_doubles(again, "/traces/kinetic_energy_per_particle"), energy) << "not the same bits";
  EXPECT_EQ(read_doubles(again, "/traces/tilt_deg"), read_doubles(fork, "/traces/tilt_deg"));

  // A state file that is not there: the point fails, naming the file.
  std::ofstream(dir / "second" / "missing.toml") << "[campaign]\nname = \"missing\"\noutput = \""
                                                 << (dir / "out3").string() << R"("

[[point]]
name = "lost"
from_state = "no-such-state.h5")" << fork_protocol;
  Child lost({CHUTECTL_PATH, "--quiet", "campaign", "run", (dir / "second" / "missing.toml").string(),
              "--servers", "127.0.0.1:" + port},
             false);
  const auto lost_status = lost.wait_for(60000ms);
  ASSERT_TRUE(lost_status.has_value());
  EXPECT_TRUE(WIFEXITED(*lost_status) && WEXITSTATUS(*lost_status) == 4) << *lost_status;
  const v1::CampaignState third = read_state(dir / "out3" / "campaign-state.json");
  ASSERT_EQ(third.points_size(), 1);
  EXPECT_EQ(third.points(0).status(), v1::CampaignPointState::FAILED);
  EXPECT_NE(third.points(0).reason().find("no-such-state.h5"), std::string::npos) << third.points(0).reason();
  std::filesystem::remove_all(dir);
}

}  // namespace
