#include "chuted/run_replay.hpp"

#include <algorithm>

#include "chute_io/checkpoint.hpp"
#include "chuted/run_command.hpp"
#include "chuted/run_dir.hpp"

namespace chute::server {

ReplayPlan plan_replay(const std::vector<v1::EventRecord>& logged,
                       const std::vector<v1::EventRecord>& logged_while_queued,
                       std::optional<std::int64_t> restored_step) {
  struct Logged {
    v1::EventRecord record;
    bool while_queued;
  };
  std::vector<Logged> records;
  for (const auto& record : logged)
    if (command_of(record.command()).kind != RunCommand::Kind::start_run) records.push_back({record, false});
  for (const auto& record : logged_while_queued) records.push_back({record, true});
  std::stable_sort(records.begin(), records.end(),
                   [](const Logged& a, const Logged& b) { return a.record.step() < b.record.step(); });
  std::vector<bool> resolved(records.size(), false);
  bool later_server_hold = false;
  for (std::size_t i = records.size(); i-- > 0;) {
    resolved[i] = later_server_hold;
    const RunCommand c = command_of(records[i].record.command());
    if (c.kind == RunCommand::Kind::hold && c.logged_by_server) later_server_hold = true;
  }
  ReplayPlan plan;
  for (std::size_t i = 0; i < records.size(); ++i) {
    const bool in_state =
        restored_step && records[i].record.step() <= *restored_step && !records[i].while_queued;
    (in_state ? plan.in_state : plan.to_apply).push_back({std::move(records[i].record), resolved[i]});
  }
  return plan;
}

std::int64_t now_floor_of(const std::vector<v1::EventRecord>& records) {
  std::int64_t floor = -1;
  for (const v1::EventRecord& r : records) {
    const v1::Request& c = r.command();
    if (c.has_start_run() || c.has_at_step() || c.has_at_time()) continue;
    floor = std::max(floor, r.step());
  }
  return floor;
}

void resume_from_log(RunSetup& setup, std::unique_ptr<eventlog::EventLogWriter> log) {
  setup.logged.add_all(log->recovered().records);  // a request already held stays as it was
  setup.now_floor = now_floor_of(log->recovered().records);
  setup.log = std::move(log);
  setup.logged_while_queued.clear();  // the log read now holds them
  setup.resume = true;
  setup.checkpoint_step =
      exists(setup.paths.checkpoint) ? chute_io::read_checkpoint_step(setup.paths.checkpoint) : -1;
}

}  // namespace chute::server
