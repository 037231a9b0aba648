#pragma once
// strut-fw's choice of watchdog (--watchdog): the board's /dev/watchdog, systemd's service
// watchdog, the first of those that is there (auto), or none. None is the default: a HIL or test
// process must not arm its host's watchdog; the board's unit passes --watchdog auto.
#include <cstdint>

namespace sb::fw::app {

enum class WatchdogMode : std::uint8_t { kNone, kAuto, kDevice, kSystemd };

inline constexpr const char* kDefaultWatchdogDevice = "/dev/watchdog";

struct WatchdogChoice {
  WatchdogMode mode = WatchdogMode::kNone;
  const char* device_path = kDefaultWatchdogDevice;
};

// "none", "auto", "systemd", "dev" or "dev:PATH". False for anything else.
bool parse_watchdog_choice(const char* text, WatchdogChoice& out);

}  // namespace sb::fw::app
