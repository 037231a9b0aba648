#pragma once
// hal::Watchdog through systemd's service watchdog (WatchdogSec= in the unit): a kick is the
// datagram "WATCHDOG=1" on the socket systemd names in NOTIFY_SOCKET (the sd_notify(3) protocol,
// spoken directly so the board image needs no libsystemd). When the kicks stop for WatchdogSec,
// systemd kills and restarts the process. stop() says "STOPPING=1".
#include <cstdint>
#include <memory>

#include "hal/linux/open_error.hpp"
#include "hal/watchdog.hpp"

namespace sb::hal {

class SystemdWatchdog;

struct SystemdWatchdogOpenResult {
  std::unique_ptr<SystemdWatchdog> watchdog;  // null when opening failed
  OpenError error;
};

class SystemdWatchdog final : public Watchdog {
 public:
  static constexpr const char* kSocketVariable = "NOTIFY_SOCKET";

  // address: a socket path, or '@name' for the abstract namespace (how systemd may name it).
  static SystemdWatchdogOpenResult open(const char* address);
  // The address in NOTIFY_SOCKET; fails with a clear error when it is unset.
  static SystemdWatchdogOpenResult open_from_environment();
  // WatchdogSec as systemd passes it (WATCHDOG_USEC, when WATCHDOG_PID is unset or this process),
  // 0 when the unit has no watchdog.
  static std::uint64_t interval_us_from_environment();

  ~SystemdWatchdog() override;
  SystemdWatchdog(const SystemdWatchdog&) = delete;
  SystemdWatchdog& operator=(const SystemdWatchdog&) = delete;

  bool kick() override { return notify("WATCHDOG=1"); }
  void stop() override { notify("STOPPING=1"); }
  // One state message ("READY=1", ...); false when the datagram was not taken.
  bool notify(const char* message);

 private:
  struct Address;
  SystemdWatchdog(int fd, std::unique_ptr<Address> address);
  int fd_ = -1;
  std::unique_ptr<Address> address_;
};

}  // namespace sb::hal
