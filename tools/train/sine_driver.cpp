#include "tools/train/sine_driver.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "firmware/topology/faces.hpp"
#include "sim_hal/virtual_robot.hpp"

namespace sb::train {

double sine_rest_length_m(const SineMuscle& m, double t_s) {
  return m.offset_m +
         m.amplitude_m * std::sin(2.0 * std::numbers::pi * m.frequency_hz * t_s + m.phase_rad);
}

SineRun run_sine(const SineController& controller, const sim::SimConfig& config, std::uint64_t seed,
                 double settle_s, double duration_s,
                 const std::function<void(const sim::VirtualRobot&, double t_s)>& on_period) {
  sim::VirtualRobot robot(config, seed);
  robot.settle(settle_s);
  const sim::Vec3 start = robot.com();
  const long periods = std::lround(duration_s * config.control_rate_hz);
  SineRun run;
  int last_face = -1;
  for (long k = 0; k < periods; ++k) {
    const double t_s = static_cast<double>(k) / config.control_rate_hz;
    for (int c = 0; c < topo::kCables; ++c) {
      robot.command_rest_length(c,
                                sine_rest_length_m(controller[static_cast<std::size_t>(c)], t_s));
    }
    robot.step_control_period();
    if (on_period) on_period(robot, t_s);
    for (int c = 0; c < topo::kCables; ++c) {
      run.max_tension_N = std::max(run.max_tension_N, robot.cable(c).tension_N);
    }
    const int face = robot.face_down();
    if (robot.contact_bits() == topo::face_node_mask(face)) {
      if (last_face >= 0 && face != last_face) ++run.flops;
      last_face = face;
    }
  }
  const sim::Vec3 end = robot.com();
  run.duration_s = static_cast<double>(periods) / config.control_rate_hz;
  run.displacement_m = std::hypot(end.x - start.x, end.y - start.y);
  return run;
}

}  // namespace sb::train
