#include "tools/cli/hil_options.hpp"

#include <sstream>
#include <stdexcept>
#include <string>

#include "firmware/topology/geometry.hpp"
#include "tools/cli/drive_fault_spec.hpp"
#include "tools/cli/run_options.hpp"

namespace sb::cli {

void HilOptions::add_to(CLI::App& cmd, bool duration_required) {
  cmd.add_option("--bus", bus, "SocketCAN interface, e.g. vcan0")->required();
  sim.add_to(cmd);
  cmd.add_option("--goal,--targets", targets, "target(s) in metres: X,Y or X,Y;X,Y;...");
  auto* d = cmd.add_option("--duration", duration_s,
                           duration_required
                               ? "seconds of closed-loop control, from when all six boards run"
                               : "seconds of closed-loop control; default: until SIGTERM/SIGINT");
  d->check(CLI::PositiveNumber);
  if (duration_required) d->required();
  cmd.add_option("--settle", settle_s, "simulated seconds to settle before serving");
  cmd.add_option("--reach-radius", reach_radius_m, "a target is reached this close (m)");
  cmd.add_option("--seed", seed, "run seed (the same as superball run's)");
  cmd.add_option("--start-face", start_face,
                 "face down at the start (0-" + std::to_string(topo::kFaces - 1) + ")")
      ->check(CLI::Range(0, topo::kFaces - 1));
  cmd.add_option("--yaw", yaw_rad, "start yaw about the vertical (rad)")
      ->each([this](const std::string&) { yaw_given = true; });
  cmd.add_option("--drop", drop_probability,
                 "fault injection: share of the virtual robot's frames it does not send")
      ->check(CLI::Range(0.0, 1.0));
  cmd.add_option("--wait-boards", wait_boards_s,
                 "start counting once all six boards report, or after this many seconds");
  cmd.add_option("--drives", drives,
                 "virtual: the muscles' frames on --bus; cia402: 24 CiA 402 drives, four per strut "
                 "on its own drive bus")
      ->check(CLI::IsMember({"virtual", "cia402"}));
  cmd.add_option("--drive-buses", drive_buses,
                 "with --drives cia402: the six drive buses, strut 0 first (comma-separated)");
  cmd.add_option("--drive-fault", drive_faults,
                 "with --drives cia402: STRUT:DRIVE:KIND, KIND fault[=CODE]@T, heartbeat@T[-T2], "
                 "emcy[=CODE]@T[-T2], sdo-abort=OBJECT, boot-fault[=CODE] (repeatable)");
  cmd.add_flag("--json", json, "print the summary as one JSON line");
  cmd.add_flag("--quiet", quiet, "no live status line");
}

sim::hil::ServerOptions HilOptions::resolve() const {
  sim::hil::ServerOptions o;
  o.sim = sim.resolve();
  if (start_face >= 0) o.sim.start.face_down = start_face;
  if (yaw_given) o.sim.start.yaw_rad = yaw_rad;
  o.seed = seed;
  o.targets = parse_targets(targets);
  o.reach_radius_m = reach_radius_m;
  o.settle_s = settle_s;
  o.duration_s = duration_s;
  o.wait_boards_s = wait_boards_s;
  o.drop_probability = drop_probability;
  o.cia402 = cia402();
  if (!o.cia402 && !drive_faults.empty()) {
    throw std::runtime_error("--drive-fault needs --drives cia402");
  }
  for (const std::string& f : drive_faults) o.drive_faults.push_back(parse_drive_fault_spec(f));
  return o;
}

std::vector<std::string> HilOptions::drive_bus_names() const {
  std::vector<std::string> names;
  std::istringstream in(drive_buses);
  for (std::string name; std::getline(in, name, ',');) {
    if (name.empty() || name == bus) {
      throw std::runtime_error("--drive-buses '" + drive_buses +
                               "': six interface names, none empty and none the robot bus");
    }
    names.push_back(name);
  }
  if (names.size() != static_cast<std::size_t>(topo::kRods)) {
    throw std::runtime_error("--drive-buses '" + drive_buses + "' names " +
                             std::to_string(names.size()) + " interfaces, not " +
                             std::to_string(topo::kRods));
  }
  return names;
}

}  // namespace sb::cli
