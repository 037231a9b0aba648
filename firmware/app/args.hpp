#pragma once
// strut-fw's command line, parsed by hand: the board image carries no host argument library.
#include <cstddef>

#include "firmware/app/watchdog_choice.hpp"

namespace sb::fw::app {

// Which muscle drives the board runs: the virtual robot's frames on the robot bus (HIL without a
// drive bus), or four CiA 402 drives on the strut's own drive bus.
enum class DriveBackend { kVirtual, kCia402 };

struct StrutFwArgs {
  const char* bus = nullptr;          // --bus IFACE (required)
  int strut = -1;                     // --strut N, 0..5 (required)
  const char* store_dir = nullptr;    // --store DIR: file-backed pool store; none: built-in pool
  bool volatile_safety = false;       // --volatile-safety: no --store, the e-stop latch in RAM
  double duration_s = 0.0;            // --duration S: stop after S seconds; 0: until a signal
  const char* stats_json = nullptr;   // --stats-json FILE: final stats; none: standard error
  WatchdogChoice watchdog{};          // --watchdog MODE (default none)
  int rt_priority = 0;                // --rt-priority N: 1..99 SCHED_FIFO + mlockall; 0: neither
  const char* config_file = nullptr;  // --config FILE: FirmwareConfig overrides (config_file.hpp)
  DriveBackend drives = DriveBackend::kVirtual;  // --drives virtual|cia402
  const char* drive_bus = nullptr;               // --drive-bus IFACE (with --drives cia402)
};

// kPrintConfig: --print-config, which needs no --bus or --strut.
enum class ArgsOutcome { kRun, kHelp, kVersion, kPrintConfig, kError };

// On kError, error holds one line (no newline) saying what is wrong.
ArgsOutcome parse_args(int argc, const char* const* argv, StrutFwArgs& out, char* error,
                       std::size_t error_size);

extern const char* const kUsage;

}  // namespace sb::fw::app
