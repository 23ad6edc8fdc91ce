#pragma once
// Runs a parsed protocol against the server: one run, its commands in
// order, waits by polling Status (progress on stderr every few seconds
// unless --quiet), and an optional background recorder that stops when the
// run ends or the protocol does.
#include <vector>

#include "chute_client/protocol.hpp"
#include "chute_client/session.hpp"

namespace chute::client {

// An exit code; throws ClientError.
int run_protocol(const Session& session, const std::vector<ProtocolStep>& steps);

}  // namespace chute::client
