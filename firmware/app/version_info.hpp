#pragma once
// What this strut-fw image is, for `strut-fw --version` and the heartbeat. Defined by a source that
// the build generates from git (cmake/write_firmware_version.cmake), so it follows the commit.
#include <cstdint>

namespace sb::fw::app {

extern const char kFirmwareVersion[];  // "0.1.0+g<12 hex digits of the commit>[.dirty]"
extern const char kFirmwareCommit[];   // the full commit hash, "" outside git
// On the bus (heartbeat firmware_version): the commit's first four hex digits as a number.
extern const std::uint16_t kFirmwareVersionId;
extern const char kFirmwareTarget[];  // the compiler's target triple, e.g. "aarch64-linux-gnu"

}  // namespace sb::fw::app
