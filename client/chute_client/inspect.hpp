#pragma once
// `chutectl inspect FILE.h5`: a human summary of a recording, a checkpoint
// or a snapshot series, told apart by the root's `format` attribute.
#include <ostream>
#include <string>

namespace chute::client {

// Exit code: 0, or 2 for a file that is not one of the three (the message on `err`).
int inspect_file(const std::string& path, std::ostream& out, std::ostream& err);

}  // namespace chute::client
