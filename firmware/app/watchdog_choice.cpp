#include "firmware/app/watchdog_choice.hpp"

#include <cstring>

namespace sb::fw::app {

bool parse_watchdog_choice(const char* text, WatchdogChoice& out) {
  out = WatchdogChoice{};
  if (std::strcmp(text, "none") == 0) return true;
  if (std::strcmp(text, "auto") == 0) {
    out.mode = WatchdogMode::kAuto;
    return true;
  }
  if (std::strcmp(text, "systemd") == 0) {
    out.mode = WatchdogMode::kSystemd;
    return true;
  }
  if (std::strcmp(text, "dev") == 0) {
    out.mode = WatchdogMode::kDevice;
    return true;
  }
  if (std::strncmp(text, "dev:", 4) == 0 && text[4] != '\0') {
    out.mode = WatchdogMode::kDevice;
    out.device_path = text + 4;
    return true;
  }
  return false;
}

}  // namespace sb::fw::app
