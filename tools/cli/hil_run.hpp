#pragma once
// `superball hil run`: hardware-in-the-loop on a real bus. The virtual robot server runs on a
// thread of this process (so the live line and the summary read its state directly); the six
// boards are separate strut-fw processes, exactly the board image, started with another bus name.
// A monitor socket logs every frame (candump -L) and measures the bus load. Fault options kill and
// restart boards, make the server drop frames, and flood the bus with garbage.
#include <string>
#include <vector>

#include "tools/cli/hil_options.hpp"

namespace sb::cli {

struct HilRunArgs {
  HilOptions common;
  std::string pool_path;       // only compared with the built-in pool: see run_hil()
  std::string strut_fw;        // empty: the one built beside this superball
  std::string emulate;         // STRUT=ARCH,...: boards run as board images (board_emulation)
  std::string strut_fw_arm64;  // the images --emulate runs
  std::string strut_fw_armhf;
  std::string log_dir;             // empty: nothing kept
  std::vector<std::string> kills;  // STRUT@T[-RESTART_T], seconds of run time
  bool storm = false;
  double storm_rate_per_s = 2000.0;
  double grace_s = 3.0;   // SIGTERM to SIGKILL
  std::string store_dir;  // DIR/strutN each; empty: new stores in the run directory
};

void run_hil(const HilRunArgs& args);

}  // namespace sb::cli
