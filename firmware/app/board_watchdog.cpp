#include "firmware/app/board_watchdog.hpp"

namespace sb::fw::app {

bool BoardWatchdog::open_device(const char* path, hal::OpenError& error) {
  hal::DevWatchdogOpenResult r = hal::DevWatchdog::open(path);
  error = r.error;
  device_ = std::move(r.watchdog);
  return device_ != nullptr;
}

bool BoardWatchdog::open_systemd(hal::OpenError& error) {
  hal::SystemdWatchdogOpenResult r = hal::SystemdWatchdog::open_from_environment();
  error = r.error;
  systemd_ = std::move(r.watchdog);
  return systemd_ != nullptr;
}

bool BoardWatchdog::open(const WatchdogChoice& choice, std::FILE* log, hal::OpenError& error) {
  error = {};
  switch (choice.mode) {
    case WatchdogMode::kNone:
      return true;
    case WatchdogMode::kDevice:
      return open_device(choice.device_path, error);
    case WatchdogMode::kSystemd:
      return open_systemd(error);
    case WatchdogMode::kAuto:
      break;
  }
  // A device held by systemd itself (RuntimeWatchdogSec) is busy: the service watchdog is next.
  hal::OpenError device_error;
  if (open_device(choice.device_path, device_error)) return true;
  hal::OpenError systemd_error;
  if (open_systemd(systemd_error)) return true;
  std::fprintf(log, "strut-fw: no watchdog (%s; %s); running without one\n", device_error.message(),
               systemd_error.message());
  return true;
}

hal::Watchdog* BoardWatchdog::get() const {
  if (device_) return device_.get();
  if (systemd_) return systemd_.get();
  return nullptr;
}

const char* BoardWatchdog::kind() const {
  if (device_) return "device";
  if (systemd_) return "systemd";
  return "none";
}

std::uint64_t BoardWatchdog::timeout_us() const {
  if (device_) return static_cast<std::uint64_t>(device_->timeout_s()) * 1'000'000u;
  if (systemd_) return hal::SystemdWatchdog::interval_us_from_environment();
  return 0;
}

void BoardWatchdog::ready() {
  if (systemd_) systemd_->notify("READY=1");
}

}  // namespace sb::fw::app
