#pragma once
// Options shared by `hil serve` and `hil run`: the bus, the simulator, the goal, the seed and the
// server's fault injection. They mean what the same options of `superball run` mean, so a HIL run
// and an in-process run with the same seed start from the same settled robot.
#include <CLI/CLI.hpp>
#include <cstdint>
#include <string>

#include "sim_hal/hil/robot_server.hpp"
#include "tools/cli/sim_options.hpp"

namespace sb::cli {

struct HilOptions {
  std::string bus;
  SimOptions sim;
  std::string targets = "100,0";
  double duration_s = 0.0;
  double settle_s = sim::hil::ServerOptions{}.settle_s;  // the server owns it
  double reach_radius_m = sim::hil::ServerOptions{}.reach_radius_m;
  std::uint64_t seed = 1;
  int start_face = -1;
  double yaw_rad = 0.0;
  bool yaw_given = false;
  double drop_probability = 0.0;
  double wait_boards_s = sim::hil::ServerOptions{}.wait_boards_s;
  bool json = false;
  bool quiet = false;

  // duration_required: `hil run` needs one; `hil serve` runs until a signal without.
  void add_to(CLI::App& cmd, bool duration_required);
  sim::hil::ServerOptions resolve() const;
};

}  // namespace sb::cli
