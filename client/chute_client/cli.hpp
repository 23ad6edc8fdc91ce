#pragma once
// chutectl's command line: parses `args` (without the program name), runs
// the subcommand and returns its exit code (errors.hpp). Output goes to
// `out` (results) and `err` (messages), so tests can run it in-process.
#include <ostream>
#include <string>
#include <vector>

namespace chute::client {

int run_cli(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

}  // namespace chute::client
