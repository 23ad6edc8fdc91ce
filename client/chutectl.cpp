// chutectl: the command-line client of chuted (see client/README.md).
#include <iostream>
#include <string>
#include <vector>

#include "chute_client/cli.hpp"
#include "chute_client/session.hpp"

int main(int argc, char** argv) {
  chute::client::install_interrupt_handler();
  const std::vector<std::string> args(argv + 1, argv + argc);
  return chute::client::run_cli(args, std::cout, std::cerr);
}
