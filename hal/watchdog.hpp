#pragma once
// The watchdog that restarts a hung board: kicked while the control loop keeps its schedule, it
// resets the board (a hardware watchdog) or has the service manager restart the process
// (systemd's WatchdogSec) when the kicks stop. Implemented in hal/linux by /dev/watchdog and by
// systemd's notification socket; tests use a fake.
namespace sb::hal {

class Watchdog {
 public:
  virtual ~Watchdog() = default;
  // The board is alive. False when the kick did not reach the watchdog (counted by the caller).
  virtual bool kick() = 0;
  // A clean stop: disarm where the watchdog allows it, so an intended exit is no reset.
  virtual void stop() = 0;
};

}  // namespace sb::hal
