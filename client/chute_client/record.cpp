#include "chute_client/record.hpp"

#include <algorithm>
#include <chrono>

#include "chute/v1/run.pb.h"
#include "chute_client/command_client.hpp"
#include "chute_client/errors.hpp"
#include "chute_client/recorder.hpp"
#include "chute_client/requests.hpp"
#include "chute_scenejson/scene_json.hpp"

namespace chute::client {

namespace {
// How long the stream may be quiet before the server is asked whether
// something was missed (runs that integrate send traces many times a second).
constexpr auto kQuietBeforeAsking = std::chrono::seconds(5);
}  // namespace

int record_run(const Session& session, const RecordOptions& options) {
  if (options.until != "finished" && options.until != "steady" && options.until != "rest")
    throw ClientError(kUsage, "--until: expected finished, steady or rest, got " + options.until);
  // Subscribe first and ask for the latest after the welcome, so that
  // nothing between the Status reply and the first live message is lost.
  StreamClient stream(*session.context, session.stream, options.run_id, session.curve);
  CommandClient commands(*session.context, session.commands, session.timeout(), session.curve);
  (void)stream.wait_welcome(join_wait(session));
  const v1::Reply reply = commands.call_ok(status_with_latest_request(options.run_id));
  if (reply.runs_size() < 1)
    throw ClientError(kServerError, "server error: runs: no run " + options.run_id + " in the Status reply");
  const v1::RunInfo& info = reply.runs(0);
  stream.take_latest(reply);
  Recorder recorder(options.path, options.append);
  if (options.append)
    for (const auto& [kind, last] : recorder.last_messages())
      stream.tracker().resume(kind, last.sequence, last.server_instance, last.step);
  else
    recorder.set_run(options.run_id, scenefile::to_json(info.scene()));
  const double start_time = info.time();
  // A run that has ended sends nothing more: record what the server still
  // holds for it (its latest messages) and stop when the stream is quiet.
  const bool already_ended = info.phase() == v1::RUN_PHASE_FINISHED ||
                             info.phase() == v1::RUN_PHASE_STOPPED || info.phase() == v1::RUN_PHASE_FAILED;
  auto quiet_since = std::chrono::steady_clock::now(), asked = quiet_since;
  std::int64_t last_step = info.step();
  // A stream quiet for long may have lost what came last (a connection
  // reset or a partition, while the run went on or ended: its end status
  // too, after which nothing more comes). The server is asked where the
  // run is, and where it has gone further, for its latest messages, which
  // go on the recording (a gap before them is marked as such).
  const auto catch_up = [&] {
    try {
      const v1::Reply now = commands.call(status_request(options.run_id));
      if (!now.ok() || now.runs_size() < 1) return;
      const v1::RunInfo& run = now.runs(0);
      const bool ended = run.phase() == v1::RUN_PHASE_FINISHED || run.phase() == v1::RUN_PHASE_STOPPED ||
                         run.phase() == v1::RUN_PHASE_FAILED;
      if (!ended && run.step() <= last_step) return;  // held or queued: nothing was missed
      const v1::Reply latest = commands.call(status_with_latest_request(options.run_id));
      if (latest.ok()) stream.take_latest(latest);
    } catch (const ClientError&) {
      // Not reachable now either: asked again at the next quiet interval.
    }
  };

  int code = kOk;
  std::ostream& err = *session.err;
  for (;;) {
    if (interrupted().load() || (options.stop && options.stop->load())) break;
    // A second's wait: a campaign keeps a recorder per point, most of them
    // waiting for a queued run, and each wake-up costs a system call or two
    // (at 200 ms, 40 idle recorders took a third of a core on a 2-core
    // machine that ran the campaign's two runs).
    std::optional<Received> received = stream.next(std::chrono::milliseconds(1000));
    if (!received) {
      const auto now = std::chrono::steady_clock::now();
      if (already_ended && now - quiet_since > std::chrono::seconds(1)) break;
      if (now - quiet_since > kQuietBeforeAsking && now - asked > kQuietBeforeAsking) {
        asked = now;
        catch_up();
      }
      continue;
    }
    quiet_since = std::chrono::steady_clock::now();
    last_step = std::max(last_step, received->message.header().step());
    recorder.write(*received);
    if (options.ready) options.ready->store(true);
    const v1::StreamMessage& m = received->message;
    if (options.duration && m.header().time() >= start_time + *options.duration) break;
    if (m.has_status()) {
      const auto event = m.status().event();
      if (event == v1::RunStatus::FAILED) {
        err << "run " << options.run_id << " failed: " << m.status().reason() << "\n";
        code = kRunFailed;
        break;
      }
      if (event == v1::RunStatus::FINISHED || event == v1::RunStatus::STOPPED) break;
      const auto state = m.status().flow_state();
      if ((options.until == "steady" && state == v1::FLOW_STATE_STEADY) ||
          (options.until == "rest" && state == v1::FLOW_STATE_AT_REST))
        break;
    }
  }
  recorder.close();
  for (const auto& [kind, gaps] : stream.tracker().gaps()) {
    std::uint64_t missing = 0;
    for (const Gap& g : gaps) missing += g.last - g.first + 1;
    err << "record: " << missing << " " << kind << " message(s) missed in " << gaps.size() << " gap(s):";
    for (const Gap& g : gaps) err << " " << g.first << "-" << g.last;
    err << "\n";
  }
  return code;
}

}  // namespace chute::client
