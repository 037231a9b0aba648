#pragma once
// The watchdog strut-fw kicks, opened as --watchdog asks (watchdog_choice.hpp).
#include <cstdint>
#include <cstdio>
#include <memory>

#include "firmware/app/watchdog_choice.hpp"
#include "hal/linux/dev_watchdog.hpp"
#include "hal/linux/systemd_watchdog.hpp"
#include "hal/watchdog.hpp"

namespace sb::fw::app {

class BoardWatchdog {
 public:
  // Opens what the choice asks for. An explicit mode that cannot be had is an error (false,
  // error says why); auto with neither says so in one line on log and runs without.
  bool open(const WatchdogChoice& choice, std::FILE* log, hal::OpenError& error);

  hal::Watchdog* get() const;
  const char* kind() const;  // "none", "device" or "systemd"
  // The watchdog's timeout where it is known (0 otherwise): what the kick interval is sized by.
  std::uint64_t timeout_us() const;
  // After setup: systemd is told the service is ready (Type=notify units wait for it).
  void ready();

 private:
  bool open_device(const char* path, hal::OpenError& error);
  bool open_systemd(hal::OpenError& error);

  std::unique_ptr<hal::DevWatchdog> device_;
  std::unique_ptr<hal::SystemdWatchdog> systemd_;
};

}  // namespace sb::fw::app
