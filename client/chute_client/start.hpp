#pragma once
// Starting a run as `chutectl start`, a protocol and a campaign do: a fork
// without a step first asks a live source run to checkpoint now, so that the
// fork starts from the source's present state (a source that has ended
// forks from its final state).
#include "chute_client/command_client.hpp"
#include "chute_client/requests.hpp"

namespace chute::client {

// The StartRun reply (checked: throws ClientError for a refusal).
v1::Reply start_run(CommandClient& commands, StartOptions options);

}  // namespace chute::client
