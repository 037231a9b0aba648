#pragma once
// The open-loop baseline the paper compares with (§II, §VI; Iscen et al. 2013): every muscle's
// rest length follows its own sine wave, whatever the sensors say. No firmware in the loop: the
// driver commands the virtual robot directly each control period, which is faithful to a
// controller that ignores its sensors.
#include <array>
#include <cstdint>
#include <functional>

#include "firmware/topology/geometry.hpp"
#include "sim_hal/config/sim_config.hpp"

namespace sb::sim {
class VirtualRobot;
}

namespace sb::train {

struct SineMuscle {
  double offset_m = 0.9;
  double amplitude_m = 0.0;
  double phase_rad = 0.0;
  double frequency_hz = 0.5;
};

using SineController = std::array<SineMuscle, topo::kCables>;

// offset + amplitude * sin(2 pi f t + phase); the robot clamps it into the motor's range and the
// motor follows at its speed limit.
double sine_rest_length_m(const SineMuscle& m, double t_s);

struct SineRun {
  double duration_s = 0.0;      // commanded time, after settling
  double displacement_m = 0.0;  // horizontal, centre of mass, from the end of settling
  double max_tension_N = 0.0;
  int flops = 0;  // changes of the resting face (ground truth)
};

// Settles the robot for at most settle_s, then drives the waves for duration_s (t = 0 at the end
// of settling). Deterministic for (controller, config, seed). on_period (optional) sees the robot
// after every control period with the wave time t_s that was commanded in it.
SineRun run_sine(
    const SineController& controller, const sim::SimConfig& config, std::uint64_t seed,
    double settle_s, double duration_s,
    const std::function<void(const sim::VirtualRobot&, double t_s)>& on_period = nullptr);

}  // namespace sb::train
