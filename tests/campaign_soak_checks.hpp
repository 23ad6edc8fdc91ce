#pragma once
// What the campaign soak (test_campaign_soak.cpp) checks in the servers'
// run directories once a campaign is done: which run each point got (by
// its label, from the StartRun record), whether its event log is whole,
// whether any command is in it twice, and the checksum of its final state.
#include <google/protobuf/util/json_util.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "chute/state_checksum.hpp"
#include "chute/v1/campaign.pb.h"
#include "chute_eventlog/event_log.hpp"
#include "chute_io/checkpoint.hpp"

namespace soak {

// The campaign state chutectl keeps (JSON), as a message; empty when unreadable.
inline chute::v1::CampaignState read_state(const std::filesystem::path& path) {
  chute::v1::CampaignState state;
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  (void)google::protobuf::util::JsonStringToMessage(text.str(), &state);
  return state;
}

struct RunOnDisk {
  std::filesystem::path dir;
  std::string label;  // StartRun.label: "<campaign>/<point>"
  bool tail_damaged = false;
  std::size_t records = 0;
  // Commands logged more than once: the same command at the same step
  // (request_id aside), counted beyond the first.
  std::size_t repeated = 0;
  std::string repeated_example;
  std::string final_checksum;  // "" when final.h5 is missing or unreadable
  std::string finished;        // the `finished` marker's text
  std::size_t mobile_particles = 0;
};

inline RunOnDisk read_run(const std::filesystem::path& dir) {
  RunOnDisk run;
  run.dir = dir;
  const auto log = chute::eventlog::read_event_log((dir / "events.log").string());
  run.tail_damaged = log.tail_damaged;
  run.records = log.records.size();
  if (!log.records.empty()) run.label = log.records.front().command().start_run().label();
  std::map<std::pair<std::int64_t, std::string>, int> seen;
  for (std::size_t i = 1; i < log.records.size(); ++i) {
    chute::v1::Request request = log.records[i].command();
    if (request.request_id() == 0) continue;  // the server's own Holds
    request.clear_request_id();
    const auto key = std::pair(log.records[i].step(), request.SerializeAsString());
    if (++seen[key] > 1) {
      ++run.repeated;
      run.repeated_example = "step " + std::to_string(key.first) + ": " + request.ShortDebugString();
    }
  }
  if (std::filesystem::exists(dir / "finished")) {
    std::ifstream in(dir / "finished");
    std::getline(in, run.finished);
  }
  try {
    const auto final_state = chute_io::read_checkpoint((dir / "final.h5").string());
    run.final_checksum = chute::state_checksum_hex(final_state.state);
    run.mobile_particles = final_state.state.particles.mobile_count();
  } catch (const std::exception&) {
    run.final_checksum.clear();
  }
  return run;
}

// Every run directory (run-*) under the given run dirs, by label.
inline std::multimap<std::string, RunOnDisk> runs_by_label(
    const std::vector<std::filesystem::path>& run_dirs) {
  std::multimap<std::string, RunOnDisk> runs;
  for (const auto& root : run_dirs) {
    if (!std::filesystem::exists(root)) continue;
    for (const auto& e : std::filesystem::directory_iterator(root))
      if (e.is_directory() && e.path().filename().string().rfind("run-", 0) == 0) {
        RunOnDisk run = read_run(e.path());
        runs.emplace(run.label, std::move(run));
      }
  }
  return runs;
}

}  // namespace soak
