#pragma once
// SIGTERM/SIGINT ask strut-fw to stop after the current cycle: the handler only sets a flag, so
// the loop finishes its cycle, writes its statistics and closes the port.
namespace sb::fw::app {

// Returns false when the handlers could not be installed.
bool install_shutdown_handlers();
bool shutdown_requested();
// The signal that asked, or 0.
int shutdown_signal();

}  // namespace sb::fw::app
