// strut-fw: the strut board's firmware process. The same binary runs on a board (--bus can0) and
// in hardware-in-the-loop against the virtual robot (--bus vcan0).
//
// Exit status: 0 after a clean stop (duration over, SIGTERM or SIGINT), 2 for bad arguments or a
// port / store that cannot be opened, 1 when the loop itself failed.
#include <cstdio>

#include "firmware/app/args.hpp"
#include "firmware/app/strut_fw.hpp"

int main(int argc, char** argv) {
  sb::fw::app::StrutFwArgs args;
  char error[256];
  switch (sb::fw::app::parse_args(argc, argv, args, error, sizeof error)) {
    case sb::fw::app::ArgsOutcome::kHelp:
      std::fputs(sb::fw::app::kUsage, stdout);
      return 0;
    case sb::fw::app::ArgsOutcome::kError:
      std::fprintf(stderr, "strut-fw: %s\n", error);
      return 2;
    case sb::fw::app::ArgsOutcome::kRun:
      break;
  }
  return sb::fw::app::run_strut_fw(args);
}
