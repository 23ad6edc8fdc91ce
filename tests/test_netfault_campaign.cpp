// A campaign over two servers behind a faulty network (netfault/fault_proxy.py:
// each chunk delayed 200 +- 50 ms, one in ten held back a further 200-1000 ms
// as a retransmission would, a connection reset now and then), with a 30 s
// partition that black-holes both servers and later one of 10 s that drops
// every connection. The campaign must end with every point run once, no
// command in any run's event log twice, and every recording whole to its
// run's end, its gaps (if the partition cost any messages) in /gaps.
// RELIABILITY.md has the figures; ctest label netfault (about 2 minutes).
#include <google/protobuf/util/json_util.h>
#include <gtest/gtest.h>
#include <hdf5.h>

#include <fstream>
#include <iostream>
#include <sstream>

#include "campaign_soak_checks.hpp"
#include "chute/v1/campaign.pb.h"
#include "chute/v1/stream.pb.h"
#include "test_child.hpp"
#include "test_h5_read.hpp"
#include "test_server_util.hpp"

using namespace server_test;

namespace {

std::string endpoint(int port) { return "tcp://127.0.0.1:" + std::to_string(port); }

std::string campaign_text(const std::string& output) {
  return R"([campaign]
name = "netfault"
output = ")" +
         output + R"("

[defaults]
protocol = """
run 0.6 tau
tilt 20
run 0.6 tau
stop
"""

[defaults.scene]
preset = "standard"
pile_count = 300
length_x = 8.0
length_y = 6.0
base = "MONOLAYER"
preparation = { settle_time = 0.5, relax_time = 0.1 }
profile = { window = 500, every = 50 }
checkpoint_interval = 2000

[[point]]
name = "source"
protocol = "run 0.5 tau\ncheckpoint\nstop"

[[grid]]
name = "g{tilt_deg}"
vary = { tilt_deg = [21, 22, 23, 24, 25, 26] }

[[grid]]
name = "fork{tilt_deg}"
from = "source"
vary = { tilt_deg = [18, 19] }
)";
}

// Messages a recording lists as missed (/gaps/<kind>: n x 2 first, last).
std::uint64_t missed(const std::string& recording) {
  const hid_t file = H5Fopen(recording.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (file < 0) return 0;
  std::uint64_t n = 0;
  for (const char* kind : {"profile", "trace", "status", "command"}) {
    const std::string path = std::string("/gaps/") + kind;
    if (H5Lexists(file, "/gaps", H5P_DEFAULT) <= 0 || H5Lexists(file, path.c_str(), H5P_DEFAULT) <= 0)
      continue;
    const hid_t d = H5Dopen2(file, path.c_str(), H5P_DEFAULT);
    const hid_t space = H5Dget_space(d);
    hsize_t dims[2] = {0, 0};
    H5Sget_simple_extent_dims(space, dims, nullptr);
    std::vector<std::uint64_t> pairs(2 * dims[0]);
    if (dims[0] > 0) H5Dread(d, H5T_NATIVE_UINT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, pairs.data());
    for (hsize_t i = 0; i < dims[0]; ++i) n += pairs[2 * i + 1] - pairs[2 * i] + 1;
    H5Sclose(space);
    H5Dclose(d);
  }
  H5Fclose(file);
  return n;
}

// One fault_proxy.py in front of a server's two ports.
struct Proxy {
  int port = 0;
  std::filesystem::path stats;
  std::optional<Child> process;
  void start(int server_port) {
    process.emplace(
        std::vector<std::string>{"/usr/bin/python3", NETFAULT_PROXY, "--map",
                                 std::to_string(port) + ":" + std::to_string(server_port), "--map",
                                 std::to_string(port + 1) + ":" + std::to_string(server_port + 1), "--stats",
                                 stats.string(), "--seed", std::to_string(port)},
        false);
  }
  std::string figures() const {
    std::ifstream in(stats);
    std::stringstream text;
    text << in.rdbuf();
    return text.str();
  }
};

}  // namespace

TEST(NetFault, ACampaignOverFaultyNetworksRunsEveryPointOnceAndItsRecordingsRecover) {
  const auto dir = temp_dir("chute-netfault");
  const std::string output = (dir / "out").string();
  const std::string file = (dir / "netfault.toml").string();
  std::ofstream(file) << campaign_text(output);
  std::array<int, 2> server_ports{free_port_pair(), free_port_pair()};
  std::array<std::optional<Chuted>, 2> servers;
  std::array<Proxy, 2> proxies;
  for (int s = 0; s < 2; ++s) {
    servers[s].emplace(endpoint(server_ports[s]), endpoint(server_ports[s] + 1),
                       (dir / ("runs-" + std::to_string(s))).string(),
                       std::vector<std::string>{"--max-runs", "1"}, CHUTED_PATH,
                       (dir / ("chuted-" + std::to_string(s) + ".log")).string());
    proxies[s].port = free_port_pair();
    proxies[s].stats = dir / ("proxy-" + std::to_string(s) + ".json");
    proxies[s].start(server_ports[s]);
  }
  ASSERT_TRUE(eventually([&] { return std::filesystem::exists(proxies[1].stats); }, 10000ms));
  Child client(
      {CHUTECTL_PATH, "--quiet", "--timeout", "5", "campaign", "run", file, "--servers",
       "127.0.0.1:" + std::to_string(proxies[0].port) + ",127.0.0.1:" + std::to_string(proxies[1].port),
       "--patience", "300"},
      false);
  const auto state_file = std::filesystem::path(output) / "campaign-state.json";
  const auto running = [&](int at_least) {
    int n = 0;
    const chute::v1::CampaignState now = soak::read_state(state_file);
    for (const auto& p : now.points())
      n += p.status() == chute::v1::CampaignPointState::DONE ||
           (p.status() == chute::v1::CampaignPointState::RUNNING && p.next_step() >= 3);
    return n >= at_least;
  };
  std::optional<int> status;
  const auto partition = [&](int signal, std::chrono::seconds length) {
    for (auto& p : proxies) p.process->send(signal);
    const auto until = std::chrono::steady_clock::now() + length;
    while (std::chrono::steady_clock::now() < until && !status) {
      status = client.wait_for(100ms);
    }
    for (auto& p : proxies) p.process->send(SIGUSR2);
  };
  // The black-holed partition once two points are under way, the dropping one once four are.
  ASSERT_TRUE(eventually([&] { return running(2); }, 180000ms)) << "the campaign never got going";
  partition(SIGUSR1, 30s);
  ASSERT_FALSE(status.has_value()) << "the client ended during the partition: " << *status;
  ASSERT_TRUE(eventually([&] { return running(5); }, 300000ms))
      << "the campaign did not go on after the partition";
  partition(SIGHUP, 10s);
  if (!status) status = client.wait_for(600000ms);
  ASSERT_TRUE(status.has_value()) << "the campaign did not end within 10 minutes of the partitions";
  EXPECT_TRUE(exited_zero(*status)) << "campaign run exited with " << *status;
  for (auto& p : proxies) p.process->send(SIGTERM);
  std::this_thread::sleep_for(1500ms);

  const chute::v1::CampaignState state = soak::read_state(state_file);
  const auto runs = soak::runs_by_label({dir / "runs-0", dir / "runs-1"});
  EXPECT_EQ(runs.size(), static_cast<std::size_t>(state.points_size())) << "runs made";
  std::uint64_t gaps = 0;
  std::size_t commands = 0;
  for (const auto& p : state.points()) {
    EXPECT_EQ(p.status(), chute::v1::CampaignPointState::DONE) << p.name() << ": " << p.reason();
    const std::string label = "netfault/" + p.name();
    ASSERT_EQ(runs.count(label), 1u) << label << ": runs made for it";
    const soak::RunOnDisk& run = runs.find(label)->second;
    EXPECT_EQ(run.repeated, 0u) << label << ": logged twice: " << run.repeated_example;
    commands += run.records - 1;
    // The recording goes on to the run's end: it has the Stop's status.
    const auto events = read_int64(p.recording(), "/status/event");
    EXPECT_TRUE(!events.empty() && events.back() == chute::v1::RunStatus::STOPPED) << p.name();
    const auto steps = read_int64(p.recording(), "/traces/step");
    EXPECT_TRUE(std::adjacent_find(steps.begin(), steps.end(), std::greater_equal<>()) == steps.end())
        << p.name() << ": trace steps repeat or go back";
    gaps += missed(p.recording());
  }
  std::cerr << "netfault: " << state.points_size() << " points, " << commands << " commands logged, "
            << "messages missed in the recordings (in /gaps): " << gaps << "\n";
  for (const auto& p : proxies) std::cerr << "netfault: proxy " << p.port << ": " << p.figures() << "\n";
  if (!HasFailure())
    std::filesystem::remove_all(dir);
  else
    std::cerr << "netfault: kept " << dir << "\n";
}
