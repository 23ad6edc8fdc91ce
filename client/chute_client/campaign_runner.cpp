#include "chute_client/campaign_runner.hpp"

#include <google/protobuf/util/json_util.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>
#include <thread>

#include "chute/v1/campaign.pb.h"
#include "chute/v1/run.pb.h"
#include "chute_client/command_client.hpp"
#include "chute_client/errors.hpp"
#include "chute_client/protocol_runner.hpp"
#include "chute_client/requests.hpp"
#include "chute_files/files.hpp"
#include "chute_scenejson/scene_json.hpp"

namespace chute::client {

namespace {

using PointState = v1::CampaignPointState;

std::int64_t now_unix() {
  return std::chrono::duration_cast<std::chrono::seconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

std::string state_path(const Campaign& c) {
  return (std::filesystem::path(c.output) / "campaign-state.json").string();
}

std::string recording_path(const Campaign& c, const CampaignPoint& p) {
  return (std::filesystem::path(c.output) / (p.name + ".h5")).string();
}

v1::CampaignState load_state(const Campaign& c) {
  v1::CampaignState state;
  std::ifstream in(state_path(c));
  if (in) {
    std::stringstream text;
    text << in.rdbuf();
    const auto status = google::protobuf::util::JsonStringToMessage(text.str(), &state);
    if (!status.ok())
      throw ClientError(kUsage,
                        state_path(c) + ": not a campaign state file: " + std::string(status.message()));
    if (state.campaign() != c.name)
      throw ClientError(kUsage, state_path(c) + " belongs to campaign " + state.campaign() + ", not " +
                                    c.name + " (give this campaign another output)");
  }
  state.set_campaign(c.name);
  for (const CampaignPoint& p : c.points) {
    const bool known = std::any_of(state.points().begin(), state.points().end(),
                                   [&](const PointState& s) { return s.name() == p.name; });
    if (!known) state.add_points()->set_name(p.name);
  }
  return state;
}

// Text written by several threads (a point's runner and its recorder).
// Recursive: stringbuf's xsputn calls overflow.
class LockedText : public std::stringbuf {
 protected:
  std::streamsize xsputn(const char* s, std::streamsize n) override {
    std::lock_guard lock(mutex_);
    return std::stringbuf::xsputn(s, n);
  }
  int_type overflow(int_type c) override {
    std::lock_guard lock(mutex_);
    return std::stringbuf::overflow(c);
  }

 public:
  std::string text() {
    std::lock_guard lock(mutex_);
    return str();
  }

 private:
  std::recursive_mutex mutex_;
};

std::string last_line(const std::string& text) {
  std::string t = text;
  while (!t.empty() && t.back() == '\n') t.pop_back();
  const auto nl = t.find_last_of('\n');
  return nl == std::string::npos ? t : t.substr(nl + 1);
}

class CampaignRun {
 public:
  CampaignRun(const Session& session, const Campaign& campaign, const CampaignOptions& options)
      : session_(session), campaign_(campaign), options_(options), state_(load_state(campaign)) {
    if (options_.servers.empty())
      options_.servers.push_back({session.commands, session.commands, session.stream});
    std::filesystem::create_directories(campaign_.output);
    save();
  }

  int run() {
    std::vector<const CampaignPoint*> to_run;
    {
      // Before any thread starts: a failed point to retry is a new attempt
      // (a new run, under a label of its own).
      std::lock_guard lock(mutex_);
      for (const CampaignPoint& p : campaign_.points) {
        PointState& s = point(p.name);
        if (s.status() == PointState::DONE) continue;
        if (s.status() == PointState::FAILED) {
          if (!options_.retry_failed) continue;
          PointState fresh;
          fresh.set_name(s.name());
          fresh.set_attempt(s.attempt() + 1);
          s = fresh;
        }
        to_run.push_back(&p);
      }
      expected_ = to_run.size();
      save();
    }
    std::vector<std::thread> threads;
    for (const CampaignPoint* p : to_run) threads.emplace_back([this, p] { run_point_or_fail(*p); });
    report_progress(true);
    while (!all_settled()) {
      report_progress(false);
      std::unique_lock lock(mutex_);
      changed_.wait_for(lock, std::chrono::seconds(1));
      // Ctrl-C wakes no condition variable: a fork waiting for its source looks again.
      if (interrupted().load()) changed_.notify_all();
    }
    for (auto& t : threads) t.join();
    report_progress(true);
    if (isatty(STDERR_FILENO) && !session_.quiet) *session_.err << "\n";
    int failed = 0;
    for (const PointState& s : state_.points())
      if (s.status() == PointState::FAILED) {
        ++failed;
        *session_.err << "campaign " << campaign_.name << ": point " << s.name() << " failed: " << s.reason()
                      << "\n";
      }
    if (interrupted().load()) {
      *session_.err << "campaign " << campaign_.name << ": interrupted; run it again to continue\n";
      return kOk;
    }
    return failed ? kRunFailed : kOk;
  }

 private:
  PointState& point(const std::string& name) {
    for (PointState& s : *state_.mutable_points())
      if (s.name() == name) return s;
    throw std::logic_error("no state for point " + name);
  }

  // Under mutex_ (or before the threads start).
  void save() {
    google::protobuf::util::JsonPrintOptions print;
    print.add_whitespace = true;
    print.preserve_proto_field_names = true;
    std::string json;
    (void)google::protobuf::util::MessageToJsonString(state_, &json, print);
    chute_files::write_text_file_atomically(state_path(campaign_), json);
  }

  void update(const std::string& name, const std::function<void(PointState&)>& change) {
    {
      std::lock_guard lock(mutex_);
      change(point(name));
      save();
    }
    changed_.notify_all();
  }

  bool all_settled() {
    std::lock_guard lock(mutex_);
    return settled_ == expected_;
  }

  // The least busy server (points assigned and not ended); a fork goes to
  // its source's server. Under mutex_.
  void assign_server(const CampaignPoint& p, PointState& s) {
    if (!s.commands().empty()) return;
    if (!p.from.empty()) {
      const PointState& source = point(p.from);
      s.set_commands(source.commands());
      s.set_stream(source.stream());
      return;
    }
    std::map<std::string, int> load;
    for (const ServerAddress& a : options_.servers) load[a.commands] = 0;
    for (const PointState& other : state_.points())
      if (other.status() == PointState::RUNNING && load.count(other.commands())) ++load[other.commands()];
    const ServerAddress* best = &options_.servers.front();
    for (const ServerAddress& a : options_.servers)
      if (load[a.commands] < load[best->commands]) best = &a;
    s.set_commands(best->commands);
    s.set_stream(best->stream);
  }

  // A point that cannot go on (its state file cannot be written, say) fails
  // alone; the others go on.
  void run_point_or_fail(const CampaignPoint& p) {
    try {
      run_point(p);
    } catch (const std::exception& e) {
      try {
        update(p.name, [&](PointState& s) {
          s.set_status(PointState::FAILED);
          s.set_reason(e.what());
        });
      } catch (const std::exception&) {
      }
      settle();
    }
  }

  void run_point(const CampaignPoint& p) {
    std::string source_run;
    if (!p.from.empty()) {
      // A fork waits for its source point to end.
      std::unique_lock lock(mutex_);
      changed_.wait(lock, [&] {
        const auto status = point(p.from).status();
        return status == PointState::DONE || status == PointState::FAILED || interrupted().load();
      });
      if (interrupted().load()) {
        lock.unlock();  // settle() takes it
        return settle();
      }
      if (point(p.from).status() == PointState::FAILED) {
        lock.unlock();
        update(p.name, [&](PointState& s) {
          s.set_status(PointState::FAILED);
          s.set_reason("its source point " + p.from + " failed");
        });
        return settle();
      }
      source_run = point(p.from).run_id();
    }
    ProtocolProgress progress;
    Session session = session_;
    std::string label = campaign_.name + "/" + p.name;
    {
      std::lock_guard lock(mutex_);
      PointState& s = point(p.name);
      assign_server(p, s);
      s.set_status(PointState::RUNNING);
      s.set_recording(recording_path(campaign_, p));
      if (s.submitted_unix() == 0) s.set_submitted_unix(now_unix());
      save();
      progress.run_id = s.run_id();
      progress.next_step = static_cast<std::size_t>(s.next_step());
      progress.clock = s.clock();
      if (s.time_step() > 0) progress.time_step = s.time_step();
      session.commands = s.commands();
      session.stream = s.stream();
      if (s.attempt() > 0) label += "#" + std::to_string(s.attempt() + 1);
    }
    changed_.notify_all();

    std::vector<ProtocolStep> steps;
    ProtocolStep start;
    start.kind = ProtocolStep::Kind::Start;
    start.line = p.line;
    start.start.scene_json = scenefile::to_json(p.scene);
    start.start.run_time = p.run_time;
    start.start.from_run = source_run;
    start.start.from_step = p.from_step;
    start.start.checkpoint_file = p.from_state;
    steps.push_back(start);
    ProtocolStep record;
    record.kind = ProtocolStep::Kind::Record;
    record.line = p.line;
    record.path = recording_path(campaign_, p);
    steps.push_back(record);
    steps.insert(steps.end(), p.protocol.begin(), p.protocol.end());

    LockedText err_text;
    std::ostream err(&err_text);
    std::ostringstream out;
    session.out = &out;
    session.err = &err;
    session.quiet = true;
    ProtocolOptions protocol;
    protocol.patience_s = options_.patience_s;
    protocol.label = label;
    protocol.wait_for_end = true;
    protocol.on_progress = [&](const ProtocolProgress& now) {
      update(p.name, [&](PointState& s) {
        s.set_run_id(now.run_id);
        s.set_next_step(static_cast<std::int64_t>(now.next_step));
        s.set_clock(now.clock);
        s.set_time_step(now.time_step);
      });
    };
    int code = kOk;
    std::string reason;
    try {
      code = run_protocol(session, steps, progress, protocol);
    } catch (const std::exception& e) {
      code = kServerError;
      reason = e.what();
    }
    if (interrupted().load()) return settle();  // still running: a later run continues it
    if (reason.empty()) reason = last_line(err_text.text());
    if (code != kOk) stop_failed_run(session, p.name);
    update(p.name, [&](PointState& s) {
      if (code == kOk) {
        s.set_status(PointState::DONE);
        s.clear_reason();
      } else {
        s.set_status(PointState::FAILED);
        s.set_reason(reason.empty() ? "exit code " + std::to_string(code) : reason);
      }
      s.set_ended_unix(now_unix());
    });
    settle();
  }

  // A failed point's run is stopped, so that it holds no slot of its
  // server's queue (a held run waits for its client for ever).
  void stop_failed_run(const Session& session, const std::string& name) {
    std::string run_id;
    {
      std::lock_guard lock(mutex_);
      run_id = point(name).run_id();
    }
    if (run_id.empty()) return;
    try {
      CommandClient client(*session.context, session.commands, session.timeout(), session.curve);
      (void)client.call(stop_request(run_id));
    } catch (const std::exception&) {
    }
  }

  void settle() {
    {
      std::lock_guard lock(mutex_);
      ++settled_;
    }
    changed_.notify_all();
  }

  // A progress bar on a terminal; a line per change otherwise.
  void report_progress(bool force) {
    if (session_.quiet) return;
    std::map<int, int> count;
    {
      std::lock_guard lock(mutex_);
      for (const PointState& s : state_.points()) ++count[s.status()];
    }
    const int total = static_cast<int>(state_.points_size());
    const int done = count[PointState::DONE], failed = count[PointState::FAILED];
    const int running = count[PointState::RUNNING], pending = count[PointState::PENDING];
    const std::string summary = std::to_string(done) + "/" + std::to_string(total) + " done, " +
                                std::to_string(running) + " running, " + std::to_string(pending) +
                                " waiting, " + std::to_string(failed) + " failed";
    const auto elapsed = std::chrono::steady_clock::now() - started_;
    const long seconds = std::chrono::duration_cast<std::chrono::seconds>(elapsed).count();
    if (isatty(STDERR_FILENO)) {
      const int width = 30;
      const int filled = total ? width * (done + failed) / total : width;
      *session_.err << "\r[" << std::string(filled, '#') << std::string(width - filled, '.') << "] "
                    << summary << ", " << seconds / 60 << "m" << seconds % 60 << "s  " << std::flush;
    } else if (force || summary != last_summary_) {
      *session_.err << "campaign " << campaign_.name << ": " << summary << " (" << seconds << " s)\n";
    }
    last_summary_ = summary;
  }

  const Session& session_;
  const Campaign& campaign_;
  CampaignOptions options_;
  v1::CampaignState state_;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::size_t settled_ = 0, expected_ = 0;  // points that ended in this run / that it runs
  std::string last_summary_;
  std::chrono::steady_clock::time_point started_ = std::chrono::steady_clock::now();
};

}  // namespace

std::vector<ServerAddress> parse_servers(const std::string& list) {
  std::vector<ServerAddress> servers;
  std::stringstream in(list);
  for (std::string item; std::getline(in, item, ',');) {
    const auto colon = item.rfind(':');
    int port = 0;
    try {
      std::size_t used = 0;
      port = std::stoi(item.substr(colon + 1), &used);
      if (used != item.size() - colon - 1) port = 0;
    } catch (const std::exception&) {
      port = 0;
    }
    if (colon == std::string::npos || colon == 0 || port <= 0 || port >= 65535)
      throw ClientError(kUsage, "--servers: expected host:port[,host:port...], got '" + item + "'");
    const std::string host = item.substr(0, colon);
    servers.push_back({item, "tcp://" + host + ":" + std::to_string(port),
                       "tcp://" + host + ":" + std::to_string(port + 1)});
  }
  if (servers.empty()) throw ClientError(kUsage, "--servers: no server given");
  return servers;
}

int run_campaign(const Session& session, const Campaign& campaign, const CampaignOptions& options) {
  CampaignRun run(session, campaign, options);
  return run.run();
}

int show_campaign_status(const Session& session, const Campaign& campaign) {
  const v1::CampaignState state = load_state(campaign);
  if (session.json) {
    *session.out << to_json_line(state) << "\n";
  }
  std::map<int, int> count;
  int queued = 0;
  double done_seconds = 0;
  int integrating = 0;
  std::ostringstream table;
  for (const PointState& s : state.points()) {
    ++count[s.status()];
    std::string where = s.run_id().empty() ? "-" : s.run_id();
    std::string detail;
    if (s.status() == PointState::RUNNING && !s.run_id().empty()) {
      try {
        CommandClient client(*session.context, s.commands(), session.timeout(), session.curve);
        const v1::Reply reply = client.call_ok(status_request(s.run_id()));
        if (reply.runs_size() > 0) {
          const v1::RunInfo& info = reply.runs(0);
          if (info.phase() == v1::RUN_PHASE_QUEUED) {
            ++queued;
            detail = "queued (position " + std::to_string(info.queue_position()) + ")";
          } else {
            ++integrating;
            std::ostringstream d;
            d << "t = " << info.time() << " tau";
            if (info.has_run_time()) d << " of " << info.run_time();
            d << (info.held() ? ", held (waiting for its client)" : "");
            detail = d.str();
          }
        }
      } catch (const ClientError& e) {
        detail = std::string("server: ") + e.what();
      }
    }
    if (s.status() == PointState::DONE && s.ended_unix() > s.submitted_unix())
      done_seconds += static_cast<double>(s.ended_unix() - s.submitted_unix());
    if (s.status() == PointState::FAILED) detail = s.reason();
    table << "  " << s.name() << "  " << v1::CampaignPointState::Status_Name(s.status()) << "  "
          << (s.commands().empty() ? "-" : s.commands()) << "  " << where
          << (detail.empty() ? "" : "  " + detail) << "\n";
  }
  const int done = count[PointState::DONE], failed = count[PointState::FAILED];
  const int running = count[PointState::RUNNING], pending = count[PointState::PENDING];
  if (!session.json) {
    *session.out << "campaign " << campaign.name << ": " << done << " done, " << running - queued
                 << " running, " << queued << " queued, " << pending << " pending, " << failed
                 << " failed (of " << state.points_size() << ")\n"
                 << table.str();
    const int left = running + pending;
    if (left == 0) {
      *session.out << "nothing left to run\n";
    } else if (done > 0) {
      // Rough: the mean wall time of the points done, over as many at once as run now.
      const double mean = done_seconds / done;
      const double eta = mean * left / std::max(1, integrating);
      *session.out << "time left: about " << static_cast<long>(eta / 60 + 0.5) << " min (mean "
                   << static_cast<long>(mean) << " s per point done, " << std::max(1, integrating)
                   << " at once)\n";
    } else {
      *session.out << "time left: unknown until a point is done\n";
    }
  }
  return failed ? kRunFailed : kOk;
}

}  // namespace chute::client
