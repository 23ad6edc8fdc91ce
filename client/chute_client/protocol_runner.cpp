#include "chute_client/protocol_runner.hpp"

#include <thread>

#include "chute/v1/run.pb.h"
#include "chute_client/command_client.hpp"
#include "chute_client/errors.hpp"
#include "chute_client/record.hpp"
#include "chute_client/requests.hpp"

namespace chute::client {

namespace {

bool ended(v1::RunPhase phase) {
  return phase == v1::RUN_PHASE_FINISHED || phase == v1::RUN_PHASE_STOPPED || phase == v1::RUN_PHASE_FAILED;
}

std::string short_state(v1::FlowState state) {
  std::string name = v1::FlowState_Name(state);
  return name.rfind("FLOW_STATE_", 0) == 0 ? name.substr(11) : name;
}

class Runner {
 public:
  explicit Runner(const Session& session)
      : session_(session), commands_(*session.context, session.commands, session.timeout()) {}

  ~Runner() { finish_recording(std::chrono::seconds(0)); }

  int run(const std::vector<ProtocolStep>& steps) {
    for (const ProtocolStep& step : steps) {
      if (interrupted().load()) {
        *session_.err << "protocol: interrupted at line " << step.line << "\n";
        break;
      }
      if (const int code = execute(step); code != kOk) return code;
    }
    finish_recording(std::chrono::seconds(5));
    return record_code_;
  }

 private:
  void say(const std::string& text) {
    if (!session_.quiet) *session_.err << text << "\n";
  }

  v1::Reply send(const v1::Request& request, int line) {
    try {
      return commands_.call_ok(request);
    } catch (const ClientError& e) {
      throw ClientError(e.code(), "line " + std::to_string(line) + ": " + e.what());
    }
  }

  v1::RunInfo status(int line) {
    const v1::Reply reply = send(status_request(run_id_), line);
    if (reply.runs_size() < 1) throw ClientError(kServerError, "server error: runs: no run " + run_id_);
    return reply.runs(0);
  }

  // Polls until done(info); reports progress every few seconds.
  int wait(const ProtocolStep& step, const std::string& what, const std::function<bool(const v1::RunInfo&)>& done) {
    auto last_report = std::chrono::steady_clock::now();
    for (;;) {
      const v1::RunInfo info = status(step.line);
      if (done(info)) return kOk;
      if (info.phase() == v1::RUN_PHASE_FAILED) {
        *session_.err << "line " << step.line << ": run " << run_id_ << " failed: " << info.failure_reason() << "\n";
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
        say("wait " + what + ": t = " + std::to_string(info.time()) + " tau, step " + std::to_string(info.step()) +
            ", tilt " + std::to_string(info.tilt_deg()) + ", " + short_state(info.flow_state()));
      }
      for (int i = 0; i < 5 && !interrupted().load(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(100));
      if (interrupted().load()) return kOk;
    }
  }

  int execute(const ProtocolStep& step) {
    using K = ProtocolStep::Kind;
    switch (step.kind) {
      case K::Start: {
        const v1::Reply reply = send(start_request(step.start), step.line);
        if (reply.runs_size() < 1) throw ClientError(kServerError, "server error: runs: StartRun reply names no run");
        run_id_ = reply.runs(0).run_id();
        *session_.out << run_id_ << "\n";
        return kOk;
      }
      case K::WaitState: {
        const std::string state = step.state;
        return wait(step, state, [state](const v1::RunInfo& info) {
          if (state == "finished") return ended(info.phase()) && info.phase() != v1::RUN_PHASE_FAILED;
          if (info.phase() == v1::RUN_PHASE_PREPARING) return false;
          return state == "steady" ? info.flow_state() == v1::FLOW_STATE_STEADY
                                   : info.flow_state() == v1::FLOW_STATE_AT_REST;
        });
      }
      case K::WaitTime: {
        const v1::RunInfo now = status(step.line);
        const bool preparing = now.phase() == v1::RUN_PHASE_PREPARING;
        const double until = (preparing ? 0.0 : now.time()) + step.duration;
        return wait(step, std::to_string(step.duration) + " tau", [until](const v1::RunInfo& info) {
          return info.phase() != v1::RUN_PHASE_PREPARING && info.time() >= until;
        });
      }
      case K::Record: {
        RecordOptions options;
        options.run_id = run_id_;
        options.path = step.path;
        options.stop = &stop_recording_;
        recorder_ = std::thread([this, options] {
          try {
            record_code_ = record_run(session_, options);
          } catch (const std::exception& e) {
            *session_.err << "record " << options.path << ": " << e.what() << "\n";
            record_code_ = kUnreachable;
          }
          recorder_done_.store(true);
        });
        return kOk;
      }
      case K::Tilt:
        return report(step, send(tilt_request(run_id_, step.theta, step.rate), step.line), "tilt");
      case K::Pause:
        return report(step, send(pause_request(run_id_), step.line), "pause");
      case K::Resume:
        return report(step, send(resume_request(run_id_), step.line), "resume");
      case K::Checkpoint:
        return report(step, send(checkpoint_request(run_id_), step.line), "checkpoint");
      case K::Stop:
        return report(step, send(stop_request(run_id_), step.line), "stop");
    }
    return kOk;
  }

  int report(const ProtocolStep& step, const v1::Reply& reply, const std::string& what) {
    say("line " + std::to_string(step.line) + ": " + what +
        (reply.has_effective_step() ? " at step " + std::to_string(reply.effective_step()) : std::string(" ok")));
    return kOk;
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
  CommandClient commands_;
  std::string run_id_;
  std::thread recorder_;
  std::atomic<bool> stop_recording_{false}, recorder_done_{false};
  int record_code_ = kOk;
};

}  // namespace

int run_protocol(const Session& session, const std::vector<ProtocolStep>& steps) {
  Runner runner(session);
  return runner.run(steps);
}

}  // namespace chute::client
