#pragma once
// hal::Watchdog on the Linux watchdog device (/dev/watchdog: the board's hardware watchdog, or
// softdog). Opening the device arms it; WDIOC_KEEPALIVE kicks it; writing the magic 'V' before
// closing disarms it (unless the driver was built with nowayout), which is what stop() does. A
// process that dies without stop() leaves the watchdog armed: the board resets when its timeout
// runs out, which is the point.
#include <memory>

#include "hal/linux/open_error.hpp"
#include "hal/watchdog.hpp"

namespace sb::hal {

class DevWatchdog;

struct DevWatchdogOpenResult {
  std::unique_ptr<DevWatchdog> watchdog;  // null when opening failed
  OpenError error;
};

class DevWatchdog final : public Watchdog {
 public:
  static DevWatchdogOpenResult open(const char* path);

  ~DevWatchdog() override;
  DevWatchdog(const DevWatchdog&) = delete;
  DevWatchdog& operator=(const DevWatchdog&) = delete;

  bool kick() override;
  void stop() override;

  // The device's timeout in seconds as the driver reports it (WDIOC_GETTIMEOUT), 0 if unknown.
  int timeout_s() const;

 private:
  explicit DevWatchdog(int fd) : fd_(fd) {}
  int fd_ = -1;
};

}  // namespace sb::hal
