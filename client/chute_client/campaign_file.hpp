#pragma once
// Campaign files (TOML, client/README.md): named points, each a scene, a
// protocol and a recording, written out one by one or as grids. The whole
// file is read and checked before anything is sent; an error names the
// file and the line.
//
//   [campaign]                 name = "...", output = "DIR" (default: the name),
//                              servers = ["host:port", ...] (optional)
//   [defaults]                 scene = {...}, run_time = T, protocol = "..." | protocol_file = "..."
//   [[point]]                  name = "...", scene = {...}, run_time, protocol | protocol_file,
//                              from = "POINT" [from_step = S]  (fork from that point's run)
//   [[grid]]                   name = "t{tilt_deg}-n{pile_count}", vary = {tilt_deg = [20, 22]},
//                              and what a point takes
//
// A scene is a table of chute.v1.Scene fields (as in scene files); the
// point's fields go over the defaults'. A protocol is the lines after
// `start` (the campaign starts and records each point itself).
#include <optional>
#include <string>
#include <vector>

#include "chute/v1/campaign.pb.h"
#include "chute/v1/scene.pb.h"
#include "chute_client/protocol.hpp"

namespace chute::client {

struct CampaignPoint {
  std::string name;
  int line = 0;  // where it is defined
  v1::Scene scene;
  std::optional<double> run_time;
  std::string from;  // the point whose run this one forks (latest state, or from_step)
  std::optional<long long> from_step;
  // A checkpoint file this point starts from, as a fork of the run that
  // wrote it (its scene holds only what changes): a state committed or
  // kept on disk, from another campaign or an earlier machine. An absolute
  // path on the server's machine; the file names it relative to itself.
  std::string from_state;
  std::vector<ProtocolStep> protocol;
  std::string protocol_text;  // as written (inline or the file's)
};

struct Campaign {
  std::string path, name, output;
  std::vector<std::string> servers;   // host:port, from the file
  std::vector<CampaignPoint> points;  // in file order (grids expanded in place)
};

// Throws ClientError(kUsage) naming "path:line".
Campaign load_campaign(const std::string& path);
Campaign parse_campaign(const std::string& text, const std::string& path);

// The campaign's points as the message `chutectl campaign plan` prints.
v1::CampaignPlan plan_of(const Campaign& campaign);

}  // namespace chute::client
