#pragma once
// Options shared by `hil serve` and `hil run`: the bus, the simulator, the goal, the seed and the
// server's fault injection. They mean what the same options of `superball run` mean, so a HIL run
// and an in-process run with the same seed start from the same settled robot.
#include <CLI/CLI.hpp>
#include <cstdint>
#include <string>
#include <vector>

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
  // --drives cia402: the muscles are CiA 402 drives on each strut's own drive bus.
  std::string drives = "virtual";
  std::string drive_buses = "vcan1,vcan2,vcan3,vcan4,vcan5,vcan6";
  std::vector<std::string> drive_faults;  // STRUT:DRIVE:KIND (drive_fault_spec.hpp)

  bool cia402() const { return drives == "cia402"; }
  // The six drive bus names, strut 0 first. Throws one line unless there are six.
  std::vector<std::string> drive_bus_names() const;

  // duration_required: `hil run` needs one; `hil serve` runs until a signal without.
  void add_to(CLI::App& cmd, bool duration_required);
  sim::hil::ServerOptions resolve() const;
};

}  // namespace sb::cli
