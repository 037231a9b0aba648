#include "firmware/app/args.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "firmware/app/realtime.hpp"
#include "firmware/topology/geometry.hpp"

namespace sb::fw::app {

const char* const kUsage =
    "usage: strut-fw --bus IFACE --strut N [--store DIR | --volatile-safety] [--duration S]\n"
    "                [--stats-json FILE]\n"
    "                [--watchdog MODE] [--rt-priority N] [--config FILE]\n"
    "                [--drives virtual|cia402 [--drive-bus IFACE]]\n"
    "       strut-fw [--config FILE] --print-config\n"
    "       strut-fw --version\n"
    "  --bus IFACE        SocketCAN interface (can0 on a board, vcan0 in HIL)\n"
    "  --strut N          this board's strut id, 0..5\n"
    "  --store DIR        directory of the A/B policy-pool store (default: built-in pool only;\n"
    "                     one that cannot be opened: built-in pool and the pool fault bit); it\n"
    "                     also keeps the e-stop latch: without one the board stays stopped\n"
    "  --volatile-safety  a bench without --store: the e-stop latch lives in RAM, so a restart\n"
    "                     forgets an e-stop (never on a robot)\n"
    "  --duration S       run S seconds, then stop (default: until SIGTERM/SIGINT)\n"
    "  --stats-json FILE  write the final statistics there (default: standard error)\n"
    "  --watchdog MODE    none (default), auto (/dev/watchdog, else systemd's), systemd\n"
    "                     (WATCHDOG=1 on NOTIFY_SOCKET), dev or dev:PATH (a watchdog device)\n"
    "  --rt-priority N    1..99: lock memory and run SCHED_FIFO at N where permitted;\n"
    "                     0 (default): normal scheduling\n"
    "  --drives KIND      virtual (default): the muscles' frames of the CAN map on --bus (the\n"
    "                     virtual robot in HIL); cia402: four CiA 402 drives (nodes 1-4) on\n"
    "                     --drive-bus\n"
    "  --drive-bus IFACE  the strut's own drive bus (can1 on a board, vcan1..6 in HIL)\n"
    "  --config FILE      firmware settings, 'key = value' lines (default: the built-in ones)\n"
    "  --print-config     print every setting in that form (after --config) and exit\n"
    "  --version          print the firmware version, target and built-in pool, and exit\n";

namespace {

// The options that take a value (--help and --print-config take none).
constexpr const char* kValueOptions[] = {
    "--bus",      "--strut",       "--store",  "--duration", "--stats-json",
    "--watchdog", "--rt-priority", "--config", "--drives",   "--drive-bus"};

bool parse_int(const char* s, int& out) {
  if (s == nullptr || *s == '\0') return false;
  errno = 0;
  char* end = nullptr;
  const long v = std::strtol(s, &end, 10);
  if (errno != 0 || *end != '\0' || v < -1'000'000 || v > 1'000'000) return false;
  out = static_cast<int>(v);
  return true;
}

bool parse_seconds(const char* s, double& out) {
  if (s == nullptr || *s == '\0') return false;
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(s, &end);
  if (errno != 0 || *end != '\0' || !std::isfinite(v) || v < 0.0) return false;
  out = v;
  return true;
}

}  // namespace

ArgsOutcome parse_args(int argc, const char* const* argv, StrutFwArgs& out, char* error,
                       std::size_t error_size) {
  out = StrutFwArgs{};
  const auto fail = [&](const char* fmt, const char* what) {
    // An argument is echoed at most this long: a bounded message (on 32-bit targets GCC's
    // -Wformat-truncation otherwise finds that an unbounded one could pass INT_MAX).
    char shown[96] = {};
    std::strncpy(shown, what, sizeof shown - 1);
    std::snprintf(error, error_size, fmt, shown);
    return ArgsOutcome::kError;
  };
  bool print_config = false;
  for (int i = 1; i < argc; ++i) {
    const char* arg = argv[i];
    if (std::strcmp(arg, "--help") == 0 || std::strcmp(arg, "-h") == 0) return ArgsOutcome::kHelp;
    if (std::strcmp(arg, "--version") == 0) return ArgsOutcome::kVersion;
    if (std::strcmp(arg, "--print-config") == 0) {
      print_config = true;
      continue;
    }
    if (std::strcmp(arg, "--volatile-safety") == 0) {
      out.volatile_safety = true;
      continue;
    }
    // Both "--opt value" and "--opt=value".
    const char* eq = std::strchr(arg, '=');
    char name[32] = {};
    const char* value = nullptr;
    if (eq != nullptr && static_cast<std::size_t>(eq - arg) < sizeof name) {
      std::memcpy(name, arg, static_cast<std::size_t>(eq - arg));
      value = eq + 1;
    } else if (std::strlen(arg) < sizeof name) {
      std::memcpy(name, arg, std::strlen(arg));
      if (i + 1 < argc) value = argv[++i];
    } else {
      return fail("unknown argument '%s' (see --help)", arg);
    }
    bool known = false;
    for (const char* option : kValueOptions) known = known || std::strcmp(name, option) == 0;
    if (!known) return fail("unknown argument '%s' (see --help)", arg);
    if (value == nullptr) return fail("%s needs a value", name);

    if (std::strcmp(name, "--bus") == 0) {
      if (*value == '\0') return fail("%s needs an interface name", name);
      out.bus = value;
    } else if (std::strcmp(name, "--strut") == 0) {
      int n = -1;
      if (!parse_int(value, n) || n < 0 || n >= topo::kRods) {
        std::snprintf(error, error_size, "--strut must be a strut id 0..%d, got '%s'",
                      topo::kRods - 1, value);
        return ArgsOutcome::kError;
      }
      out.strut = n;
    } else if (std::strcmp(name, "--store") == 0) {
      out.store_dir = value;
    } else if (std::strcmp(name, "--duration") == 0) {
      if (!parse_seconds(value, out.duration_s)) {
        return fail("--duration must be a number of seconds >= 0, got '%s'", value);
      }
    } else if (std::strcmp(name, "--config") == 0) {
      if (*value == '\0') return fail("%s needs a file name", name);
      out.config_file = value;
    } else if (std::strcmp(name, "--watchdog") == 0) {
      if (!parse_watchdog_choice(value, out.watchdog)) {
        return fail("--watchdog must be none, auto, systemd, dev or dev:PATH, got '%s'", value);
      }
    } else if (std::strcmp(name, "--rt-priority") == 0) {
      int n = -1;
      if (!parse_int(value, n) || n < 0 || n > kMaxRtPriority) {
        std::snprintf(error, error_size, "--rt-priority must be 0 (off) or 1..%d, got '%s'",
                      kMaxRtPriority, value);
        return ArgsOutcome::kError;
      }
      out.rt_priority = n;
    } else if (std::strcmp(name, "--drives") == 0) {
      if (std::strcmp(value, "virtual") == 0) {
        out.drives = DriveBackend::kVirtual;
      } else if (std::strcmp(value, "cia402") == 0) {
        out.drives = DriveBackend::kCia402;
      } else {
        return fail("--drives must be virtual or cia402, got '%s'", value);
      }
    } else if (std::strcmp(name, "--drive-bus") == 0) {
      if (*value == '\0') return fail("%s needs an interface name", name);
      out.drive_bus = value;
    } else {
      out.stats_json = value;
    }
  }
  if (print_config) return ArgsOutcome::kPrintConfig;
  if (out.bus == nullptr) return fail("%s", "missing --bus IFACE (see --help)");
  if (out.strut < 0) return fail("%s", "missing --strut N (see --help)");
  if (out.volatile_safety && out.store_dir != nullptr) {
    std::snprintf(error, error_size, "--volatile-safety is for a board without --store");
    return ArgsOutcome::kError;
  }
  if (out.drives == DriveBackend::kCia402 && out.drive_bus == nullptr) {
    return fail("%s", "--drives cia402 needs --drive-bus IFACE (the strut's own drive bus)");
  }
  if (out.drives == DriveBackend::kVirtual && out.drive_bus != nullptr) {
    return fail("%s", "--drive-bus is the CiA 402 drives' bus: give --drives cia402 with it");
  }
  if (out.drive_bus != nullptr && std::strcmp(out.drive_bus, out.bus) == 0) {
    return fail("--drive-bus must be another interface than --bus (%s)", out.bus);
  }
  return ArgsOutcome::kRun;
}

}  // namespace sb::fw::app
