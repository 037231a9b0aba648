#include "tools/cli/hil_options.hpp"

#include <string>

#include "firmware/topology/geometry.hpp"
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
  return o;
}

}  // namespace sb::cli
