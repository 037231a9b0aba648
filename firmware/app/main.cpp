// strut-fw: the strut board's firmware process. The same binary runs on a board (--bus can0) and
// in hardware-in-the-loop against the virtual robot (--bus vcan0).
//
// Exit status: 0 after a clean stop (duration over, SIGTERM or SIGINT), 2 for bad arguments, a bad
// --config file or a port / store / watchdog that cannot be opened, 1 when the loop itself failed.
#include <cstdio>

#include "firmware/app/args.hpp"
#include "firmware/app/config_file.hpp"
#include "firmware/app/strut_fw.hpp"
#include "firmware/app/version_banner.hpp"

int main(int argc, char** argv) {
  sb::fw::app::StrutFwArgs args;
  char error[256];
  const sb::fw::app::ArgsOutcome outcome =
      sb::fw::app::parse_args(argc, argv, args, error, sizeof error);
  switch (outcome) {
    case sb::fw::app::ArgsOutcome::kHelp:
      std::fputs(sb::fw::app::kUsage, stdout);
      return 0;
    case sb::fw::app::ArgsOutcome::kVersion:
      sb::fw::app::write_version(stdout);
      return 0;
    case sb::fw::app::ArgsOutcome::kError:
      std::fprintf(stderr, "strut-fw: %s\n", error);
      return 2;
    case sb::fw::app::ArgsOutcome::kRun:
    case sb::fw::app::ArgsOutcome::kPrintConfig:
      break;
  }
  // Before anything is opened: a bad setting stops the board before it touches the bus.
  sb::fw::FirmwareConfig config{};
  if (args.config_file != nullptr &&
      sb::fw::app::read_config_file(args.config_file, config, stderr) != 0) {
    return 2;
  }
  if (outcome == sb::fw::app::ArgsOutcome::kPrintConfig) {
    sb::fw::app::write_config(config, stdout);
    return 0;
  }
  return sb::fw::app::run_strut_fw(args, config);
}
