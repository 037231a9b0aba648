#pragma once
// Process supervision of `hil run`: the six strut-fw boards as child processes. Starts them, kills
// and restarts them on the --kill schedule, notices a board that ends on its own, and stops them
// all at the end. Every pid it starts is in a ChildGuard, so no error path leaves orphans behind.
#include <sys/types.h>

#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include "firmware/topology/geometry.hpp"
#include "sim_hal/hil/robot_server.hpp"
#include "sim_hal/lockstep/lockstep_runner.hpp"
#include "tools/cli/hil_children.hpp"

namespace sb::cli {

struct KillSpec {
  sim::BoardKill when;  // in run time; parsed by parse_kill_spec
  bool killed = false;
  bool restarted = false;
};

struct BoardRun {
  pid_t pid = -1;
  std::string stats_path;
  std::string end;  // how it ended
  bool killed_by_us = false;
  double cpu_s = -1.0;  // user + system, from wait4; -1 when not known
};

struct Board {
  std::vector<BoardRun> runs;
  bool running() const { return !runs.empty() && runs.back().end.empty(); }
};

using Boards = std::array<Board, topo::kRods>;

// The strut-fw to run: `given`, or the one built beside this superball. Throws one line when it
// is not an executable.
std::string strut_fw_path(const std::string& given);

class BoardSupervisor {
 public:
  struct Setup {
    // Per strut, the argv that starts its board: strut-fw, or qemu-user and a board image
    // (board_emulation.hpp); the board's options follow.
    std::array<std::vector<std::string>, topo::kRods> commands;
    std::string bus;
    std::filesystem::path dir;  // board logs and stats files
    double board_duration_s = 0.0;
    double grace_s = 3.0;
    std::vector<KillSpec> kills;
    std::filesystem::path store_dir;       // each board's store is store_dir/strutN (empty: none)
    std::vector<std::string> drive_buses;  // empty: virtual drives; else strut s: --drives cia402
                                           // --drive-bus drive_buses[s]
  };
  explicit BoardSupervisor(Setup setup) : s_(std::move(setup)), guard_(s_.grace_s) {}

  void spawn_all();
  // The kill schedule, in run time; nothing before the server is armed.
  void apply_kills(const sim::hil::ServerSnapshot& snap);
  // A board that ended without being told to is an error (appended to `errors`).
  void reap_unexpected(double run_time_s, std::vector<std::string>& errors);
  // SIGTERM, then SIGKILL after the grace time; an unclean stop is an error.
  void stop_all(std::vector<std::string>& errors);

  const Boards& boards() const { return boards_; }

 private:
  void spawn(int strut);

  Setup s_;
  Boards boards_{};
  ChildGuard guard_;
};

}  // namespace sb::cli
