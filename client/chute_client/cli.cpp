#include "chute_client/cli.hpp"

#include <CLI/CLI.hpp>
#include <algorithm>
#include <functional>
#include <optional>

#include "chute_client/campaign_file.hpp"
#include "chute_client/campaign_runner.hpp"
#include "chute_client/command_client.hpp"
#include "chute_client/errors.hpp"
#include "chute_client/inspect.hpp"
#include "chute_client/plot.hpp"
#include "chute_client/protocol.hpp"
#include "chute_client/protocol_runner.hpp"
#include "chute_client/record.hpp"
#include "chute_client/requests.hpp"
#include "chute_client/session.hpp"
#include "chute_client/start.hpp"
#include "chute_client/watch.hpp"

namespace chute::client {

namespace {

const char* kExitCodes =
    "Exit codes: 0 success, 1 the server answered with an error (the message names the field),\n"
    "2 bad command-line usage (or an unreadable scene/protocol file), 3 the server could not be\n"
    "reached or did not answer within --timeout, 4 the run failed.";

void print_run(const Session& s, const v1::RunInfo& info) {
  if (s.json) {
    *s.out << to_json_line(info) << "\n";
    return;
  }
  *s.out << info.run_id() << "  " << run_phase_name(info.phase()) << "  step " << info.step() << "  t "
         << info.time() << " tau  tilt " << info.tilt_deg() << " deg  "
         << flow_state_text(info.flow_state(), info.flow_window_tau(), info.flow_trend_window_tau());
  if (!info.label().empty()) *s.out << "  " << info.label();
  if (info.phase() == v1::RUN_PHASE_QUEUED) *s.out << "  (queue position " << info.queue_position() << ")";
  if (info.held()) *s.out << "  (held at step " << info.hold_step() << ")";
  if (!info.origin().run_id().empty() || !info.origin().file().empty())
    *s.out << "  (from " << (info.origin().run_id().empty() ? info.origin().file() : info.origin().run_id())
           << " at step " << info.origin().step() << ")";
  if (!info.snapshot_series().empty()) *s.out << "  (snapshots: " << info.snapshot_series() << ")";
  if (!info.failure_reason().empty()) *s.out << "  (" << info.failure_reason() << ")";
  if (!info.warning().empty()) *s.out << "  (warning: " << info.warning() << ")";
  *s.out << "\n";
}

// A command that changes a run: text output is its effective step.
int print_change(const Session& s, const v1::Reply& reply) {
  if (s.json)
    *s.out << to_json_line(reply) << "\n";
  else if (reply.has_effective_step())
    *s.out << reply.effective_step() << "\n";
  else if (!s.quiet)
    *s.out << "ok\n";
  return kOk;
}

}  // namespace

int run_cli(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  Session s;
  s.out = &out;
  s.err = &err;
  CLI::App app{"chutectl: commands, protocols, live view and HDF5 recording for chuted runs.", "chutectl"};
  app.footer(kExitCodes);
  app.fallthrough();
  app.require_subcommand(1);
  app.add_option("--commands", s.commands, "the server's command endpoint (ROUTER)")->capture_default_str();
  app.add_option("--stream", s.stream, "the server's stream endpoint (XPUB)")->capture_default_str();
  app.set_version_flag("--version", std::string("chutectl ") + CHUTE_VERSION);
  app.add_option("--timeout", s.timeout_s, "seconds to wait for a reply")
      ->capture_default_str()
      ->check(CLI::Validator(
          [](const std::string& text) -> std::string {
            try {
              std::size_t used = 0;
              const double t = std::stod(text, &used);
              if (used == text.size() && t > 0 && t <= 86400) return "";
            } catch (const std::exception&) {
            }
            return "expected a number of seconds in (0, 86400], got " + text;
          },
          "SECONDS"));
  app.add_flag("--json", s.json, "machine-readable output: one JSON object per line");
  app.add_flag("--quiet", s.quiet, "no progress or informational messages");
  std::string server_key, client_key;
  app.add_option("--server-key", server_key,
                 "the server's public key file (its .pub): talk CURVE to a server that authenticates");
  app.add_option("--client-key", client_key,
                 "this client's key pair file (chutectl keygen), with --server-key");
  app.set_config("--config", "", "read options from this file (TOML or INI: server-key = \"...\", ...)");

  std::function<int()> action;
  std::string run_id;
  auto needs_run = [&](CLI::App* sub) { sub->add_option("RUN", run_id, "the run's id")->required(); };

  StartOptions start;
  std::optional<long long> n;
  std::optional<double> theta, run_time;
  auto* start_cmd = app.add_subcommand("start", "start a run; prints its id");
  start_cmd->add_option("--preset", start.preset, "a built-in scene: standard, initiation, cessation");
  start_cmd->add_option("--scene", start.scene_file, "a scene file (Protobuf JSON of chute.v1.Scene)");
  start_cmd->add_option("--n", n, "override: mobile particles N");
  start_cmd->add_option("--theta", theta, "override: tilt after settling [deg]");
  start_cmd->add_option("--time", run_time, "run time after its first step [tau]; not given: until stop");
  std::optional<long long> from_step;
  start_cmd->add_option("--from", start.from_run,
                        "fork this run: start from its latest checkpoint (a live run is checkpointed now)");
  start_cmd->add_option("--at-step", from_step, "with --from: its latest checkpoint at or before this step")
      ->check(CLI::NonNegativeNumber);
  start_cmd->add_option("--checkpoint-file", start.checkpoint_file,
                        "start from this checkpoint (a path on the server)");
  start_cmd->add_option("--lammps-data", start.lammps_data_file,
                        "start from this LAMMPS data file (a path on the server; type 1 mobile, 2 base)");
  start_cmd->add_flag("--hold", start.hold_at_start,
                      "hold the run at its first step until `chutectl hold` moves it");
  start_cmd->callback([&] {
    action = [&] {
      start.n = n;
      start.theta = theta;
      start.run_time = run_time;
      start.from_step = from_step;
      CommandClient client(*s.context, s.commands, s.timeout(), s.curve);
      const v1::Reply reply = start_run(client, start);
      if (s.json)
        out << to_json_line(reply) << "\n";
      else if (reply.runs_size() > 0)
        out << reply.runs(0).run_id() << "\n";
      return kOk;
    };
  });

  // --at-step / --at-time on every command that changes a run.
  std::optional<long long> at_step;
  std::optional<double> at_time;
  auto schedulable = [&](CLI::App* sub) {
    auto* step_opt = sub->add_option("--at-step", at_step, "apply after this step (not given: at once)")
                         ->check(CLI::NonNegativeNumber);
    sub->add_option("--at-time", at_time, "apply at the step nearest this simulated time [tau]")
        ->check(CLI::NonNegativeNumber)
        ->excludes(step_opt);
  };
  auto scheduled = [&](v1::Request request) {
    if (at_step) schedule_at_step(request, *at_step);
    if (at_time) schedule_at_time(request, *at_time);
    return request;
  };

  double tilt_deg = 0;
  std::optional<double> rate;
  auto* tilt_cmd = app.add_subcommand("tilt", "set a run's tilt; prints the step it takes effect after");
  needs_run(tilt_cmd);
  tilt_cmd->add_option("THETA", tilt_deg, "the new tilt [deg]")->required();
  tilt_cmd->add_option("--rate", rate, "ramp at this rate [deg/tau]; not given: a step change")
      ->check(CLI::PositiveNumber);
  schedulable(tilt_cmd);
  tilt_cmd->callback([&] {
    action = [&] {
      CommandClient client(*s.context, s.commands, s.timeout(), s.curve);
      return print_change(s, client.call_ok(scheduled(tilt_request(run_id, tilt_deg, rate))));
    };
  });

  std::optional<long long> hold_step;
  std::string hold_until;
  auto* hold_cmd = app.add_subcommand(
      "hold", "let a run integrate up to STEP and wait there (or until a flow state); neither: release it");
  needs_run(hold_cmd);
  auto* hold_step_opt =
      hold_cmd->add_option("STEP", hold_step, "the step to hold at")->check(CLI::NonNegativeNumber);
  hold_cmd->add_option("--until", hold_until, "hold at the first classification finding this state")
      ->check(CLI::IsMember({"steady", "rest"}))
      ->excludes(hold_step_opt);
  schedulable(hold_cmd);
  hold_cmd->callback([&] {
    action = [&] {
      const v1::FlowState until = hold_until.empty()       ? v1::FLOW_STATE_UNSPECIFIED
                                  : hold_until == "steady" ? v1::FLOW_STATE_STEADY
                                                           : v1::FLOW_STATE_AT_REST;
      CommandClient client(*s.context, s.commands, s.timeout(), s.curve);
      return print_change(s, client.call_ok(scheduled(hold_request(run_id, hold_step, until))));
    };
  });

  struct Simple {
    const char* name;
    const char* help;
    v1::Request (*make)(const std::string&);
  };
  for (const Simple& simple :
       {Simple{"pause", "pause a run", pause_request},
        Simple{"resume", "resume a paused run", resume_request}, Simple{"stop", "stop a run", stop_request},
        Simple{"checkpoint", "checkpoint a run now", checkpoint_request}}) {
    auto* sub = app.add_subcommand(simple.name, simple.help);
    needs_run(sub);
    schedulable(sub);
    auto make = simple.make;
    sub->callback([&, make] {
      action = [&, make] {
        CommandClient client(*s.context, s.commands, s.timeout(), s.curve);
        return print_change(s, client.call_ok(scheduled(make(run_id))));
      };
    });
  }

  auto status_action = [&] {
    CommandClient client(*s.context, s.commands, s.timeout(), s.curve);
    const v1::Reply reply = client.call_ok(status_request(run_id));
    int code = kOk;
    for (const v1::RunInfo& info : reply.runs()) {
      print_run(s, info);
      if (!run_id.empty() && info.phase() == v1::RUN_PHASE_FAILED) code = kRunFailed;
    }
    return code;
  };
  auto* status_cmd =
      app.add_subcommand("status", "a run's state (every run's without RUN); exit 4 if RUN failed");
  status_cmd->add_option("RUN", run_id, "the run's id");
  status_cmd->callback([&] { action = status_action; });
  auto* list_cmd = app.add_subcommand("list", "every run's state");
  list_cmd->callback([&] {
    run_id.clear();
    action = status_action;
  });

  RecordOptions record;
  auto* record_cmd = app.add_subcommand(
      "record", "record a run's stream to HDF5 until it ends (or --until, --duration, Ctrl-C)");
  needs_run(record_cmd);
  record_cmd->add_option("-o,--output", record.path, "the HDF5 file to write (truncated)")->required();
  record_cmd
      ->add_option("--until", record.until, "stop when the run is finished (or stopped), steady or at rest")
      ->check(CLI::IsMember({"finished", "steady", "rest"}))
      ->capture_default_str();
  record_cmd->add_option("--duration", record.duration, "stop after this much simulated time [tau]")
      ->check(CLI::PositiveNumber);
  record_cmd->callback([&] {
    action = [&] {
      record.run_id = run_id;
      return record_run(s, record);
    };
  });

  std::string protocol_file;
  auto* protocol_cmd = app.add_subcommand("protocol", "run a scripted tilt protocol (see client/README.md)");
  protocol_cmd->add_option("FILE", protocol_file, "the protocol file")->required();
  protocol_cmd->callback([&] { action = [&] { return run_protocol(s, load_protocol(protocol_file)); }; });

  std::string campaign_file, servers;
  CampaignOptions campaign_options;
  auto* campaign_cmd =
      app.add_subcommand("campaign", "run a campaign file over one or more servers (client/README.md)");
  campaign_cmd->require_subcommand(1);
  auto* campaign_run = campaign_cmd->add_subcommand(
      "run", "submit and record every point; run it again to continue after a stop (nothing runs twice)");
  campaign_run->add_option("FILE", campaign_file, "the campaign file (TOML)")->required();
  campaign_run->add_option(
      "--servers", servers,
      "host:port,... (commands on port, stream on port + 1); default: the file's, else --commands/--stream");
  campaign_run
      ->add_option("--patience", campaign_options.patience_s,
                   "seconds a server may be unreachable (restarting) before its points fail")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  campaign_run->add_flag("--retry-failed", campaign_options.retry_failed, "run the failed points again");
  campaign_run->callback([&] {
    action = [&] {
      const Campaign campaign = load_campaign(campaign_file);
      if (!servers.empty())
        campaign_options.servers = parse_servers(servers);
      else if (!campaign.servers.empty()) {
        std::string list;
        for (const auto& server : campaign.servers) list += (list.empty() ? "" : ",") + server;
        campaign_options.servers = parse_servers(list);
      }
      return run_campaign(s, campaign, campaign_options);
    };
  });
  auto* campaign_status =
      campaign_cmd->add_subcommand("status", "points done, running, queued, pending and failed");
  campaign_status->add_option("FILE", campaign_file, "the campaign file (TOML)")->required();
  campaign_status->callback(
      [&] { action = [&] { return show_campaign_status(s, load_campaign(campaign_file)); }; });

  auto* campaign_plan = campaign_cmd->add_subcommand(
      "plan",
      "the campaign's points as read (grids expanded, scenes over the defaults); --json: one JSON line");
  campaign_plan->add_option("FILE", campaign_file, "the campaign file (TOML)")->required();
  campaign_plan->callback([&] {
    action = [&] {
      const v1::CampaignPlan plan = plan_of(load_campaign(campaign_file));
      if (s.json) {
        *s.out << to_json_line(plan) << "\n";
        return kOk;
      }
      *s.out << "campaign " << plan.campaign() << ": " << plan.points_size() << " points, recordings in "
             << plan.output() << "/\n";
      for (const v1::CampaignPlannedPoint& p : plan.points())
        *s.out << "  " << p.name() << (p.from().empty() ? "" : "  (forks " + p.from() + ")")
               << (p.from_state().empty() ? "" : "  (from the state " + p.from_state() + ")") << "\n";
      return kOk;
    };
  });

  std::string inspected;
  auto* inspect_cmd = app.add_subcommand("inspect", "summarise a recording, checkpoint or snapshot file");
  inspect_cmd->add_option("FILE", inspected, "the HDF5 file")->required();
  inspect_cmd->callback([&] { action = [&] { return inspect_file(inspected, out, err); }; });

  std::string plotted, plot_dir;
  std::optional<double> average_from;
  auto* plot_cmd =
      app.add_subcommand("plot", "PNGs of a recording's profiles and energy trace (prints their paths)");
  plot_cmd->add_option("FILE", plotted, "the recording (HDF5)")->required();
  plot_cmd->add_option("-o,--output", plot_dir, "folder for the PNGs (default: the recording's)");
  plot_cmd->add_option("--average-from", average_from,
                       "start of the averaged frames [tau] (default: the last third)");
  plot_cmd->callback([&] { action = [&] { return plot_file(plotted, plot_dir, average_from, out, err); }; });

  auto* shutdown_cmd = app.add_subcommand(
      "shutdown", "checkpoint every run and stop the server (a restart resumes them); may need an admin key");
  shutdown_cmd->callback([&] {
    action = [&] {
      CommandClient client(*s.context, s.commands, s.timeout(), s.curve);
      v1::Request request;
      request.mutable_shutdown();
      const v1::Reply reply = client.call_ok(request);
      if (s.json) out << to_json_line(reply) << "\n";
      return kOk;
    };
  });

  std::string key_path;
  auto* keygen_cmd = app.add_subcommand("keygen", "write a new CURVE key pair to FILE (secret) and FILE.pub");
  keygen_cmd->add_option("FILE", key_path, "the key pair file to write")->required();
  keygen_cmd->callback([&] {
    action = [&] {
      generate_key_files(key_path);
      if (!s.quiet) out << key_path << "\n" << key_path << ".pub\n";
      return kOk;
    };
  });

  auto* watch_cmd = app.add_subcommand("watch", "live view of a run's profiles and kinetic energy");
  needs_run(watch_cmd);
  watch_cmd->callback([&] { action = [&] { return watch_run(s, run_id); }; });

  for (CLI::App* sub : app.get_subcommands({})) sub->footer(kExitCodes);

  try {
    std::vector<std::string> reversed(args.rbegin(), args.rend());
    app.parse(reversed);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e, out, err);
    return code == 0 ? kOk : kUsage;
  }
  if (!action) return kUsage;
  try {
    s.curve = read_curve_keys(server_key, client_key);
    zmq::context_t context(1);
    s.context = &context;
    return action();
  } catch (const ClientError& e) {
    err << "chutectl: " << e.what() << "\n";
    return e.code();
  } catch (const std::exception& e) {
    err << "chutectl: " << e.what() << "\n";
    return kUnreachable;
  }
}

}  // namespace chute::client
