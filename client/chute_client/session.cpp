#include "chute_client/session.hpp"

#include <csignal>

namespace chute::client {

namespace {
std::atomic<bool> g_interrupted{false};
extern "C" void on_sigint(int) {
  g_interrupted.store(true);
  std::signal(SIGINT, SIG_DFL);
}
}  // namespace

std::atomic<bool>& interrupted() { return g_interrupted; }

void install_interrupt_handler() { std::signal(SIGINT, on_sigint); }

}  // namespace chute::client
