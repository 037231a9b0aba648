#include "tools/cli/hil_stop_signal.hpp"

#include <cerrno>
#include <csignal>
#include <cstring>
#include <stdexcept>

namespace sb::cli {
namespace {

std::atomic<bool> g_stop{false};
static_assert(std::atomic<bool>::is_always_lock_free, "the signal handler needs a lock-free flag");

void on_signal(int /*sig*/) {
  g_stop.store(true, std::memory_order_relaxed);
}

}  // namespace

void install_hil_stop_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  for (int sig : {SIGINT, SIGTERM}) {
    if (sigaction(sig, &sa, nullptr) != 0) {
      throw std::runtime_error(std::string("cannot install signal handlers: ") +
                               std::strerror(errno));
    }
  }
}

const std::atomic<bool>& hil_stop_requested() {
  return g_stop;
}

}  // namespace sb::cli
