#pragma once
// SIGTERM/SIGINT ask a HIL verb to stop: the handler only sets a flag the loops poll, so every
// child is still stopped in order and the summary is still printed.
#include <atomic>

namespace sb::cli {

// Installs the handlers (once); throws std::runtime_error when it cannot.
void install_hil_stop_handlers();
const std::atomic<bool>& hil_stop_requested();

}  // namespace sb::cli
