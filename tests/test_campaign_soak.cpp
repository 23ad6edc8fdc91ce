// The campaign soak (RELIABILITY.md): a campaign of many small points over
// two real servers whose run directories share a small disk, while servers
// and the campaign client are killed with SIGKILL at random and the disk
// fills up and is freed again. Run again and again until done, every point
// must be run once (one run per point over both servers), no command may be
// in a run's event log twice, no log may end damaged, and every point's
// final state must have the checksum of the same point run by a server that
// nothing disturbs. Campaigns follow one another until the soak's time is
// up (at least one).
//
//   CHUTE_CAMPAIGN_SOAK_SECONDS   how long to go on starting campaigns (0: one campaign)
//   CHUTE_CAMPAIGN_SOAK_POINTS    points per campaign
//   CHUTE_CAMPAIGN_SOAK_VARIANTS  distinct points (scene, tilt, protocol); the points repeat them
//   CHUTE_CAMPAIGN_SOAK_EVERY     mean seconds between two faults
//   CHUTE_CAMPAIGN_SOAK_SEED      the faults' random sequence
//   CHUTE_SOAK_CHUTED, CHUTE_SOAK_CHUTECTL   other binaries than the build's (a copy, so
//                                 that a long soak goes on with the same ones while the tree is rebuilt)
#include <google/protobuf/util/json_util.h>
#include <gtest/gtest.h>
#include <sys/mount.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <iostream>
#include <random>
#include <sstream>

#include "campaign_soak_checks.hpp"
#include "chute/v1/campaign.pb.h"
#include "test_child.hpp"
#include "test_server_util.hpp"

using namespace server_test;

namespace {

double env_number(const char* name, double fallback) {
  const char* v = std::getenv(name);
  if (!v || !*v) return fallback;
  try {
    return std::stod(v);
  } catch (const std::exception&) {
    ADD_FAILURE() << name << ": expected a number, got '" << v << "'";
    return fallback;
  }
}

// Variant k: a small pile poured, run, tilted (a ramp in every other one), run, stopped.
std::string point_table(const std::string& name, int k) {
  std::ostringstream t;
  t << "[[point]]\nname = \"" << name << "\"\nscene = { tilt_deg = " << 20 + k % 6 << ", seed = " << 1 + k
    << " }\nprotocol = \"\"\"\nrun 0.3 tau\ntilt " << 22 + k % 5 << (k % 2 ? " rate=20" : "")
    << "\nrun 0.3 tau\nstop\n\"\"\"\n\n";
  return t.str();
}

std::string campaign_text(const std::string& name, const std::string& output, int points, int variants,
                          bool reference) {
  std::ostringstream t;
  t << "[campaign]\nname = \"" << name << "\"\noutput = \"" << output << "\"\n\n"
    << "[defaults.scene]\npreset = \"standard\"\npile_count = 150\nlength_x = 6.0\nlength_y = 5.0\n"
    << "base = \"MONOLAYER\"\npreparation = { settle_time = 0.3, relax_time = 0.1 }\n"
    << "profile = { window = 500, every = 100 }\ncheckpoint_interval = 1000\n\n";
  // Streamed, not added: GCC 12's -Wrestrict misreads short string sums here.
  for (int i = 0; i < (reference ? variants : points); ++i) {
    std::ostringstream point;
    if (!reference) point << "p" << i << "-";
    point << "v" << i % variants;
    t << point_table(point.str(), i % variants);
  }
  return t.str();
}

const char* program(const char* variable, const char* built) {
  const char* other = std::getenv(variable);
  return other && *other ? other : built;
}
const char* const kChuted = program("CHUTE_SOAK_CHUTED", CHUTED_PATH);
const char* const kChutectl = program("CHUTE_SOAK_CHUTECTL", CHUTECTL_PATH);

// Lines of a server's log that say a write failed (the full disk reached it).
int log_write_failures(const std::filesystem::path& log) {
  std::ifstream in(log);
  int n = 0;
  for (std::string line; std::getline(in, line);)
    n += line.find("could not") != std::string::npos || line.find("cannot be written") != std::string::npos;
  return n;
}

std::string endpoint(int port) { return "tcp://127.0.0.1:" + std::to_string(port); }

// Fills the file system that holds `file` to the last byte.
void fill(const std::filesystem::path& file) {
  std::ofstream out(file, std::ios::binary);
  const std::string block(64 * 1024, 'x');
  while (out.write(block.data(), static_cast<std::streamsize>(block.size()))) {
  }
  out.close();
  std::ofstream small(file.string() + ".tail", std::ios::binary);
  for (int i = 0; i < 64 * 1024 && small.put('x'); ++i) {
  }
}

void free_space(const std::filesystem::path& file) {
  std::error_code ignored;
  std::filesystem::remove(file, ignored);
  std::filesystem::remove(file.string() + ".tail", ignored);
}

struct Figures {
  int campaigns = 0, points = 0, server_kills = 0, client_kills = 0, client_runs = 0, disk_fills = 0;
  double disk_full_s = 0;
  int write_failures = 0;  // server log lines: a write that failed
  int states_compared = 0, states_equal = 0;
  std::size_t particles_compared = 0, commands_logged = 0, repeated = 0;
};

// The figures so far (after each campaign, so that a soak cut short still says what it did).
void report_figures(const Figures& f, double seconds, int points, int variants) {
  std::cerr << "campaign soak: " << seconds << " s, " << f.campaigns << " campaign(s) of " << points
            << " points (" << variants << " variants), " << f.points << " points, " << f.server_kills
            << " server kills, " << f.client_kills << " client kills (" << f.client_runs << " client runs), "
            << f.disk_fills << " disk fills (full " << f.disk_full_s << " s in all; " << f.write_failures
            << " failed writes logged by the servers), " << f.commands_logged << " commands logged, "
            << f.repeated << " logged twice, final states " << f.states_equal << " of " << f.states_compared
            << " as the undisturbed run's (" << f.particles_compared << " mobile particles compared)\n";
}

// A server of the soak: its ports, its run directory, its logs (one per start).
struct SoakServer {
  int port = 0;
  std::filesystem::path run_dir, log;
  std::optional<Chuted> process;
  int starts = 0;
  std::filesystem::path log_of(int start) const { return log.string() + "." + std::to_string(start); }
  void start() {
    process.emplace(endpoint(port), endpoint(port + 1), run_dir.string(),
                    std::vector<std::string>{"--max-runs", "1"}, kChuted, log_of(starts++).string());
  }
  int write_failures() const {
    int n = 0;
    for (int i = 0; i < starts; ++i) n += log_write_failures(log_of(i));
    return n;
  }
};

class CampaignSoak : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = temp_dir("chute-campaign-soak");
    disk_ = dir_ / "disk";
    std::filesystem::create_directories(disk_);
    if (::mount("tmpfs", disk_.c_str(), "tmpfs", 0, "size=48m") == 0) {
      mounted_ = true;
    } else {
      std::cerr << "campaign soak: cannot mount a tmpfs (" << std::strerror(errno)
                << "; it needs root): the run directories are on the ordinary disk and it never fills\n";
    }
  }
  void TearDown() override {
    if (mounted_) ::umount2(disk_.c_str(), MNT_DETACH);
    if (!HasFailure())
      std::filesystem::remove_all(dir_);
    else
      std::cerr << "campaign soak: kept " << dir_ << "\n";
  }

  // Each variant run once by a server that nothing disturbs: its final state's checksum.
  std::map<int, std::string> reference(int variants) {
    const auto out = dir_ / "reference";
    const auto file = dir_ / "reference.toml";
    std::ofstream(file) << campaign_text("soak-reference", out.string(), 0, variants, true);
    SoakServer server{free_port_pair(), dir_ / "reference-runs", dir_ / "reference-chuted.log", {}};
    server.start();
    Child client({kChutectl, "--quiet", "campaign", "run", file.string(), "--servers",
                  "127.0.0.1:" + std::to_string(server.port)},
                 false);
    const auto status = client.wait_for(std::chrono::milliseconds(600000));
    EXPECT_TRUE(status && exited_zero(*status)) << "the reference campaign did not end well";
    std::map<int, std::string> sums;
    for (const auto& [label, run] : soak::runs_by_label({server.run_dir})) {
      const int k = std::stoi(label.substr(label.rfind("/v") + 2));
      sums[k] = run.final_checksum;
      EXPECT_FALSE(run.final_checksum.empty()) << label << ": no final state";
    }
    EXPECT_EQ(sums.size(), static_cast<std::size_t>(variants));
    return sums;
  }

  std::filesystem::path dir_, disk_;
  bool mounted_ = false;
};

TEST_F(CampaignSoak, KilledServersAndClientsAndAFullDiskLoseNothing) {
  const double seconds = env_number("CHUTE_CAMPAIGN_SOAK_SECONDS", 0);
  const int points = static_cast<int>(env_number("CHUTE_CAMPAIGN_SOAK_POINTS", 6));
  const int variants = std::max(1, static_cast<int>(env_number("CHUTE_CAMPAIGN_SOAK_VARIANTS", 3)));
  const double every = env_number("CHUTE_CAMPAIGN_SOAK_EVERY", 4);
  std::mt19937_64 random(static_cast<std::uint64_t>(env_number("CHUTE_CAMPAIGN_SOAK_SEED", 1)));
  const auto uniform = [&](double a, double b) {
    return std::uniform_real_distribution<double>(a, b)(random);
  };

  const auto started = std::chrono::steady_clock::now();
  const std::map<int, std::string> sums = reference(variants);
  ASSERT_FALSE(HasFailure());
  const auto elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  };
  std::cerr << "campaign soak: reference states of " << variants << " variants in " << elapsed() << " s\n";

  Figures f;
  const auto filler = disk_ / "filler";
  for (int round = 0; round == 0 || elapsed() < seconds; ++round) {
    const std::string name = "soak-" + std::to_string(round);
    const auto out = dir_ / (name + "-out");
    const auto file = dir_ / (name + ".toml");
    std::ofstream(file) << campaign_text(name, out.string(), points, variants, false);
    std::array<SoakServer, 2> servers;
    for (int s = 0; s < 2; ++s) {
      servers[s].port = free_port_pair();
      servers[s].run_dir = disk_ / (name + "-runs-" + std::to_string(s));
      servers[s].log = dir_ / (name + "-chuted-" + std::to_string(s) + ".log");
      servers[s].start();
    }
    const std::vector<std::string> argv = {
        kChutectl,
        "--quiet",
        "campaign",
        "run",
        file.string(),
        "--servers",
        "127.0.0.1:" + std::to_string(servers[0].port) + ",127.0.0.1:" + std::to_string(servers[1].port),
        "--patience",
        "900"};
    std::optional<Child> client;
    client.emplace(argv, false);
    ++f.client_runs;
    std::optional<std::chrono::steady_clock::time_point> full_until;
    std::chrono::steady_clock::time_point full_since;
    auto next_fault =
        std::chrono::steady_clock::now() + std::chrono::duration_cast<std::chrono::milliseconds>(
                                               std::chrono::duration<double>(uniform(0.5, 2 * every)));
    const auto round_started = std::chrono::steady_clock::now();
    bool done = false;
    while (!done) {
      ASSERT_LT(std::chrono::steady_clock::now() - round_started, std::chrono::hours(2))
          << name << " did not end in 2 hours";
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
      const auto now = std::chrono::steady_clock::now();
      if (full_until && now >= *full_until) {
        free_space(filler);
        f.disk_full_s += std::chrono::duration<double>(now - full_since).count();
        full_until.reset();
      }
      if (auto status = client->wait_for(std::chrono::milliseconds(0))) {
        const chute::v1::CampaignState state = soak::read_state(out / "campaign-state.json");
        int settled = 0;
        for (const auto& p : state.points()) {
          ASSERT_NE(p.status(), chute::v1::CampaignPointState::FAILED)
              << name << ": " << p.name() << ": " << p.reason();
          settled += p.status() == chute::v1::CampaignPointState::DONE;
        }
        if (settled == points && exited_zero(*status)) {
          done = true;
          continue;
        }
        if (settled < points) {
          client.emplace(argv, false);  // ended otherwise (killed): run again
          ++f.client_runs;
        }
        continue;
      }
      if (now < next_fault) continue;
      next_fault = now + std::chrono::duration_cast<std::chrono::milliseconds>(
                             std::chrono::duration<double>(uniform(0.2, 2 * every)));
      // The first three faults are one of each kind, so that a short soak meets them all.
      const int faults = f.server_kills + f.client_kills + f.disk_fills;
      const double pick = faults < 3 && round == 0 ? 0.1 + 0.4 * faults : uniform(0, 1);
      if (pick < 0.5) {
        SoakServer& s = servers[pick < 0.25 ? 0 : 1];
        s.process->kill(SIGKILL);
        ++f.server_kills;
        std::this_thread::sleep_for(std::chrono::milliseconds(static_cast<int>(uniform(0, 2000))));
        s.start();
      } else if (pick < 0.8) {
        client.reset();  // SIGKILL
        ++f.client_kills;
        client.emplace(argv, false);
        ++f.client_runs;
      } else if (mounted_ && !full_until) {
        fill(filler);
        ++f.disk_fills;
        full_since = now;
        full_until = now + std::chrono::duration_cast<std::chrono::milliseconds>(
                               std::chrono::duration<double>(uniform(2, 5 * every)));
      }
    }
    if (full_until) {
      free_space(filler);
      f.disk_full_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - full_since).count();
    }
    for (auto& s : servers) {
      s.process.reset();
      f.write_failures += s.write_failures();
    }
    ++f.campaigns;
    f.points += points;

    // Every point once, whole, with the undisturbed run's final state.
    const chute::v1::CampaignState state = soak::read_state(out / "campaign-state.json");
    const auto runs = soak::runs_by_label({servers[0].run_dir, servers[1].run_dir});
    EXPECT_EQ(runs.size(), static_cast<std::size_t>(points)) << name << ": runs on disk";
    for (const auto& p : state.points()) {
      const std::string label = name + "/" + p.name();
      ASSERT_EQ(runs.count(label), 1u) << label << ": runs made for it";
      const soak::RunOnDisk& run = runs.find(label)->second;
      EXPECT_FALSE(run.tail_damaged) << label << ": its event log ends damaged";
      EXPECT_EQ(run.repeated, 0u) << label << ": logged twice: " << run.repeated_example;
      EXPECT_NE(run.finished.find("stopped"), std::string::npos) << label << ": " << run.finished;
      const int k = std::stoi(p.name().substr(p.name().rfind("-v") + 2));
      ++f.states_compared;
      f.particles_compared += run.mobile_particles;
      f.commands_logged += run.records - 1;
      f.repeated += run.repeated;
      if (run.final_checksum == sums.at(k))
        ++f.states_equal;
      else
        ADD_FAILURE() << label << ": final state " << run.final_checksum << ", undisturbed " << sums.at(k);
    }
    std::cerr << "campaign soak: " << name << " done; ";
    report_figures(f, elapsed(), points, variants);
    if (!HasFailure())
      for (auto& s : servers) std::filesystem::remove_all(s.run_dir);  // room on the small disk
  }
  report_figures(f, elapsed(), points, variants);
}

}  // namespace
