#include "firmware/app/shutdown_signal.hpp"

#include <csignal>

namespace sb::fw::app {
namespace {

volatile std::sig_atomic_t g_signal = 0;

extern "C" void on_shutdown_signal(int sig) {
  g_signal = sig;
}

}  // namespace

bool install_shutdown_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_shutdown_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;
  return sigaction(SIGTERM, &sa, nullptr) == 0 && sigaction(SIGINT, &sa, nullptr) == 0;
}

bool shutdown_requested() {
  return g_signal != 0;
}

int shutdown_signal() {
  return g_signal;
}

}  // namespace sb::fw::app
