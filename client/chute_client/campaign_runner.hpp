#pragma once
// Runs a campaign (campaign_file.hpp) over one or more servers: every point
// is submitted to the least busy server (a fork goes where its source ran),
// where it waits in that server's queue; each point's protocol is carried
// out as a schedule (protocol_runner.hpp) and recorded to
// <output>/<point>.h5. The state file <output>/campaign-state.json says
// where each point is; running the same campaign again skips what is done,
// continues what was running (after the client, a server or the machine
// stopped) and starts what is left, so that no point runs twice. A failed
// point is reported with its reason and does not stop the others.
#include <string>
#include <vector>

#include "chute_client/campaign_file.hpp"
#include "chute_client/session.hpp"

namespace chute::client {

struct ServerAddress {
  std::string name;  // as given: host:port
  std::string commands, stream;
};

// "host:port,host:port": commands on port, stream on port + 1 (chuted's
// default layout, 5555 and 5556). Throws ClientError(kUsage).
std::vector<ServerAddress> parse_servers(const std::string& list);

struct CampaignOptions {
  std::vector<ServerAddress> servers;  // empty: the session's --commands / --stream
  double patience_s = 300;             // how long a server may be away before its points fail
  bool retry_failed = false;           // run failed points again (each as a new run)
};

// Exit code: 0 every point done, 4 one failed, 2 bad input; throws ClientError.
int run_campaign(const Session& session, const Campaign& campaign, const CampaignOptions& options);
// Points done / running / queued / pending / failed, with a rough estimate
// of the time left. Exit code 0 (4 if a point failed).
int show_campaign_status(const Session& session, const Campaign& campaign);

}  // namespace chute::client
