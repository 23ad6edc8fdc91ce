#include "chute_client/protocol_runner.hpp"

#include <cmath>
#include <filesystem>
#include <functional>
#include <optional>
#include <sstream>
#include <thread>

#include "chute/v1/run.pb.h"
#include "chute_client/command_client.hpp"
#include "chute_client/errors.hpp"
#include "chute_client/record.hpp"
#include "chute_client/requests.hpp"
#include "chute_client/start.hpp"

namespace chute::client {

namespace {

bool ended(v1::RunPhase phase) {
  return phase == v1::RUN_PHASE_FINISHED || phase == v1::RUN_PHASE_STOPPED || phase == v1::RUN_PHASE_FAILED;
}

std::string short_state(v1::FlowState state) {
  std::string name = v1::FlowState_Name(state);
  return name.rfind("FLOW_STATE_", 0) == 0 ? name.substr(11) : name;
}

// As people write numbers: 5, 0.25, 1e-05.
std::string plain(double x) {
  std::ostringstream s;
  s << x;
  return s.str();
}

class Runner {
 public:
  Runner(const Session& session, ProtocolProgress progress, const ProtocolOptions& options)
      : session_(session),
        options_(options),
        commands_(*session.context, session.commands, session.timeout(), session.curve),
        run_id_(progress.run_id),
        clock_(progress.clock),
        time_step_(progress.time_step),
        next_(progress.next_step) {}

  ~Runner() { finish_recording(std::chrono::seconds(0)); }

  int run(const std::vector<ProtocolStep>& steps) {
    // Continuing: the recording that an earlier step started goes on.
    for (std::size_t i = 0; i < next_ && i < steps.size(); ++i) {
      if (steps[i].kind == ProtocolStep::Kind::Record)
        start_recorder(steps[i], std::filesystem::exists(steps[i].path));
      if (steps[i].kind == ProtocolStep::Kind::Stop) stopped_ = true;
    }
    for (; next_ < steps.size(); ++next_) {
      const ProtocolStep& step = steps[next_];
      if (interrupted().load()) {
        *session_.err << "protocol: interrupted at line " << step.line << "\n";
        return kOk;
      }
      if (const int code = execute(step); code != kOk) return code;
      // Interrupted within the step: it may not be done; a later run does it again.
      if (interrupted().load()) return kOk;
      if (options_.on_progress)
        options_.on_progress(ProtocolProgress{run_id_, next_ + 1, clock_, time_step_});
    }
    release();
    if (options_.wait_for_end && !interrupted().load()) {
      const ProtocolStep& last = steps.back();
      const int code = wait(last, "the end of the run", [](const v1::RunInfo& info) {
        return ended(info.phase()) && info.phase() != v1::RUN_PHASE_FAILED;
      });
      if (code != kOk) return code;
      finish_recording(std::chrono::seconds(30));
    } else {
      finish_recording(std::chrono::seconds(5));
    }
    return record_code_;
  }

 private:
  void say(const std::string& text) {
    if (!session_.quiet) *session_.err << text << "\n";
  }

  // With patience, a server that does not answer is asked again (it may be
  // restarting, or the network slow), under the same request_id: a copy of
  // a command the run has logged is answered with its step and not applied
  // again (commands.proto). A refusal the server calls transient (a full
  // disk: nothing was logged) is tried again too, every few seconds.
  v1::Reply send(v1::Request request, int line) {
    const auto give_up = std::chrono::steady_clock::now() +
                         std::chrono::milliseconds(static_cast<long long>(options_.patience_s * 1000));
    if (request.request_id() == 0) request.set_request_id(commands_.fresh_id());
    for (;;) {
      try {
        return commands_.call_ok(request);
      } catch (const ClientError& e) {
        const bool again = e.code() == kUnreachable || e.transient();
        if (again && std::chrono::steady_clock::now() < give_up && !interrupted().load()) {
          say("line " + std::to_string(line) + ": " + e.what() + "; asking again");
          std::this_thread::sleep_for(std::chrono::seconds(e.transient() ? 3 : 1));
          continue;
        }
        throw ClientError(e.code(), "line " + std::to_string(line) + ": " + e.what(), e.transient());
      }
    }
  }

  // The run this client started under options_.label, if the server has one.
  std::optional<v1::RunInfo> labelled_run(int line) {
    if (options_.label.empty()) return std::nullopt;
    const v1::Reply reply = send(status_request(""), line);
    for (const v1::RunInfo& info : reply.runs())
      if (info.label() == options_.label) return info;
    return std::nullopt;
  }

  // The command at the protocol's clock.
  v1::Reply send_scheduled(v1::Request request, int line) {
    request.set_request_id(scheduled_id());
    return send(schedule_at_step(request, clock_), line);
  }

  // A labelled protocol (a campaign's point) numbers its commands by the
  // label and the step of the protocol, so that a client started again
  // after it was killed sends a command it may have sent already under
  // the same id: the server answers the copy without applying it twice.
  // Without a label: a fresh id, kept while the command is asked again.
  std::uint64_t scheduled_id() {
    if (options_.label.empty()) return commands_.fresh_id();
    std::uint64_t hash = 14695981039346656037ull;  // FNV-1a
    for (const unsigned char c : options_.label) hash = (hash ^ c) * 1099511628211ull;
    if (next_ != id_step_) sent_in_step_ = 0;
    id_step_ = next_;
    const std::uint64_t within = (static_cast<std::uint64_t>(next_) << 4) | (sent_in_step_++ & 0xf);
    return ((hash << 20) ^ (within & 0xfffff)) | (1ull << 63);
  }

  v1::RunInfo status(int line) {
    const v1::Reply reply = send(status_request(run_id_), line);
    if (reply.runs_size() < 1) throw ClientError(kServerError, "server error: runs: no run " + run_id_);
    return reply.runs(0);
  }

  // The status once the run has its state: while a resumed run is queued or
  // preparing, its hold is not yet the one its log sets.
  v1::RunInfo settled_status(int line) {
    for (;;) {
      const v1::RunInfo info = status(line);
      const bool waiting = info.phase() == v1::RUN_PHASE_PREPARING || info.phase() == v1::RUN_PHASE_QUEUED;
      if (!waiting || interrupted().load()) return info;
      std::this_thread::sleep_for(
          std::chrono::milliseconds(info.phase() == v1::RUN_PHASE_QUEUED ? 1000 : 100));
    }
  }

  // Sends a command at the clock; a refusal as past is taken as done when
  // `applied` says the command is in (its reply was lost and it was sent again).
  void send_or_find_applied(const v1::Request& request, int line,
                            const std::function<bool(const v1::RunInfo&)>& applied) {
    try {
      send_scheduled(request, line);
    } catch (const ClientError& e) {
      if (e.code() != kServerError || std::string(e.what()).find(" is past") == std::string::npos) throw;
      if (!applied(status(line))) throw;
    }
  }

  // Polls until done(info); reports progress every few seconds. Often at
  // first (a held run waits for the next command), then less (many points
  // of a campaign poll one server), and rarely for a queued run.
  int wait(const ProtocolStep& step, const std::string& what,
           const std::function<bool(const v1::RunInfo&)>& done) {
    const auto started = std::chrono::steady_clock::now();
    auto last_report = started;
    for (;;) {
      const v1::RunInfo info = status(step.line);
      if (done(info)) return kOk;
      if (info.phase() == v1::RUN_PHASE_FAILED) {
        *session_.err << "line " << step.line << ": run " << run_id_ << " failed: " << info.failure_reason()
                      << "\n";
        return kRunFailed;
      }
      if (ended(info.phase())) {
        *session_.err << "line " << step.line << ": run " << run_id_ << " ended ("
                      << v1::RunPhase_Name(info.phase()) << ") while waiting for " << what << "\n";
        return kRunFailed;
      }
      const auto now = std::chrono::steady_clock::now();
      if (now - last_report >= std::chrono::seconds(5)) {
        last_report = now;
        // A paused run goes on when someone resumes it (a protocol's time is simulated time).
        if (info.phase() == v1::RUN_PHASE_PAUSED)
          say("line " + std::to_string(step.line) + ": " + what + ": " + run_id_ + " is paused at step " +
              std::to_string(info.step()) + "; waiting until it is resumed");
        else
          say("line " + std::to_string(step.line) + ": " + what + ": t = " + plain(info.time()) +
              " tau, step " + std::to_string(info.step()) + ", tilt " + plain(info.tilt_deg()) + " deg, " +
              short_state(info.flow_state()));
      }
      if (interrupted().load()) return kOk;
      const bool early = now - started < std::chrono::seconds(2);
      std::this_thread::sleep_for(std::chrono::milliseconds(info.phase() == v1::RUN_PHASE_QUEUED ? 1000
                                                            : early                              ? 50
                                                                                                 : 200));
    }
  }

  int execute(const ProtocolStep& step) {
    using K = ProtocolStep::Kind;
    switch (step.kind) {
      case K::Start: {
        StartOptions options = step.start;
        options.hold_at_start = true;
        options.label = options_.label;
        v1::RunInfo started;
        if (auto existing = labelled_run(step.line)) {
          // Started before this client was stopped: the same run, never a second one.
          started = *existing;
          say("line " + std::to_string(step.line) + ": " + options_.label + " is " + started.run_id() +
              " already");
        } else {
          v1::Reply reply;
          try {
            reply = start_run(commands_, options);
          } catch (const ClientError& e) {
            if ((e.code() != kUnreachable && !e.transient()) || options_.patience_s <= 0)
              throw ClientError(e.code(), "line " + std::to_string(step.line) + ": " + e.what());
            // Perhaps accepted and the reply lost: look for it, else ask again
            // (a transient refusal made nothing: ask again once there may be space).
            say("line " + std::to_string(step.line) + ": " + e.what() + "; asking again");
            std::this_thread::sleep_for(std::chrono::seconds(e.transient() ? 3 : 1));
            return execute(step);
          }
          if (reply.runs_size() < 1)
            throw ClientError(kServerError, "server error: runs: StartRun reply names no run");
          started = reply.runs(0);
        }
        run_id_ = started.run_id();
        clock_ = started.has_hold_step() ? started.hold_step() : started.step();
        time_step_ = started.scene().time_step();
        *session_.out << run_id_ << "\n";
        say("line " + std::to_string(step.line) + ": started " + run_id_ + " (held at step " +
            std::to_string(clock_) + " until the protocol moves it)");
        return kOk;
      }
      case K::WaitState: {
        const std::string state = step.state;
        if (state == "finished") {
          release();
          return wait(step, "wait finished", [](const v1::RunInfo& info) {
            return ended(info.phase()) && info.phase() != v1::RUN_PHASE_FAILED;
          });
        }
        const v1::FlowState wanted = state == "steady" ? v1::FLOW_STATE_STEADY : v1::FLOW_STATE_AT_REST;
        // `within`: the server holds at whichever comes first, the state or this step.
        const std::optional<long long> limit =
            step.within ? std::optional(clock_ + std::llround(*step.within / time_step_)) : std::nullopt;
        const auto at_limit = [&](const v1::RunInfo& info) {
          return limit && info.has_hold_step() && info.hold_step() == *limit;
        };
        // Continuing a protocol, the hold may be in already, or reached.
        const auto reached = [&](const v1::RunInfo& info) {
          return info.hold_reached_flow_state() == wanted && info.has_hold_step() &&
                 info.hold_step() >= clock_;
        };
        const auto asked = [&](const v1::RunInfo& info) {
          return info.hold_until_flow_state() == wanted && (!limit || at_limit(info));
        };
        const v1::RunInfo before = settled_status(step.line);
        if (!asked(before) && !reached(before))
          send_or_find_applied(hold_request(run_id_, limit, wanted), step.line,
                               [&](const v1::RunInfo& info) { return asked(info) || reached(info); });
        const int code = wait(step, "wait " + state, [&](const v1::RunInfo& info) {
          return info.held() &&
                 (info.hold_until_flow_state() == v1::FLOW_STATE_UNSPECIFIED || at_limit(info));
        });
        if (code != kOk) return code;
        const v1::RunInfo info = status(step.line);
        clock_ = info.hold_step();
        if (info.hold_until_flow_state() == v1::FLOW_STATE_UNSPECIFIED)
          say("line " + std::to_string(step.line) + ": " + state + " at step " + std::to_string(clock_) +
              " (t = " + plain(info.time()) + " tau)");
        else
          say("line " + std::to_string(step.line) + ": not " + state + " within " + plain(*step.within) +
              " tau: held at step " + std::to_string(clock_) + " (t = " + plain(info.time()) + " tau)");
        return kOk;
      }
      case K::WaitTime: {
        const long long target = clock_ + std::llround(step.duration / time_step_);
        // Continuing a protocol, the hold may have been moved already.
        const auto moved = [target](const v1::RunInfo& info) {
          return info.has_hold_step() && info.hold_step() == target;
        };
        if (!moved(settled_status(step.line)))
          send_or_find_applied(hold_request(run_id_, target), step.line, moved);
        clock_ = target;
        return wait(step, "run " + plain(step.duration) + " tau",
                    [target](const v1::RunInfo& info) { return info.held() && info.step() >= target; });
      }
      case K::Record: {
        start_recorder(step, false);
        // The run is held at the clock: it moves on only once the recording
        // has its first message, so that every run of the protocol records the same.
        return wait(step, "record " + step.path,
                    [this](const v1::RunInfo&) { return recorder_ready_.load() || recorder_done_.load(); });
      }
      case K::Tilt:
        return report(step, send_scheduled(tilt_request(run_id_, step.theta, step.rate), step.line), "tilt");
      case K::Pause:
        return report(step, send_scheduled(pause_request(run_id_), step.line), "pause");
      case K::Resume:
        return report(step, send_scheduled(resume_request(run_id_), step.line), "resume");
      case K::Checkpoint:
        return report(step, send_scheduled(checkpoint_request(run_id_), step.line), "checkpoint");
      case K::Stop: {
        stopped_ = true;
        try {
          return report(step, send_scheduled(stop_request(run_id_), step.line), "stop");
        } catch (const ClientError& e) {
          // Continuing a protocol whose stop was applied already.
          if (e.code() == kServerError &&
              std::string(e.what()).find(run_id_ + " has ended") != std::string::npos)
            return kOk;
          throw;
        }
      }
    }
    return kOk;
  }

  int report(const ProtocolStep& step, const v1::Reply& reply, const std::string& what) {
    say("line " + std::to_string(step.line) + ": " + what +
        (reply.has_effective_step() ? " at step " + std::to_string(reply.effective_step())
                                    : std::string(" ok")));
    return kOk;
  }

  // Lets the run go on past the protocol's clock (once).
  void release() {
    if (run_id_.empty() || stopped_ || released_) return;
    released_ = true;
    try {
      const v1::RunInfo info = status(0);
      if (ended(info.phase())) return;
      // With patience like every command: a release lost to a slow network
      // would leave the run held, and this client waiting for its end, for ever.
      send_scheduled(hold_request(run_id_, std::nullopt), 0);
    } catch (const ClientError& e) {
      *session_.err << "protocol: could not release " << run_id_ << " from its hold at step " << clock_
                    << ": " << e.what() << "\n";
    }
  }

  void start_recorder(const ProtocolStep& step, bool append) {
    RecordOptions options;
    options.run_id = run_id_;
    options.path = step.path;
    options.stop = &stop_recording_;
    options.ready = &recorder_ready_;
    options.append = append;
    recorder_ = std::thread([this, options] {
      try {
        record_code_ = record_run(session_, options);
      } catch (const std::exception& e) {
        *session_.err << "record " << options.path << ": " << e.what() << "\n";
        record_code_ = kUnreachable;
      }
      recorder_done_.store(true);
    });
  }

  // The recorder ends by itself when the run ends; else it is told to
  // after `grace`.
  void finish_recording(std::chrono::seconds grace) {
    if (!recorder_.joinable()) return;
    std::thread stopper([this, grace] {
      const auto end = std::chrono::steady_clock::now() + grace;
      while (std::chrono::steady_clock::now() < end && !recorder_done_.load())
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
      stop_recording_.store(true);
    });
    recorder_.join();
    stopper.join();
  }

  const Session& session_;
  const ProtocolOptions& options_;
  CommandClient commands_;
  std::string run_id_;
  long long clock_ = 0;      // the protocol's clock: the step its next command applies at
  double time_step_ = 1e-4;  // the run's dt [tau]
  std::size_t next_ = 0;     // the step being carried out
  bool stopped_ = false, released_ = false;
  std::size_t id_step_ = 0, sent_in_step_ = 0;  // scheduled_id(): the step, the commands it sent
  std::thread recorder_;
  std::atomic<bool> stop_recording_{false}, recorder_done_{false}, recorder_ready_{false};
  int record_code_ = kOk;
};

}  // namespace

int run_protocol(const Session& session, const std::vector<ProtocolStep>& steps, ProtocolProgress progress,
                 const ProtocolOptions& options) {
  Runner runner(session, std::move(progress), options);
  return runner.run(steps);
}

}  // namespace chute::client
