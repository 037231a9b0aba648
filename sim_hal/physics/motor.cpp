#include "sim_hal/physics/motor.hpp"

#include <algorithm>

namespace sb::sim {

void Motor::command(double target_rest_length_m, const MotorLimits& limits) {
  if (stuck) return;
  target_m = std::clamp(target_rest_length_m, limits.min_rest_length_m, limits.max_rest_length_m);
}

void Motor::step(double tension_N, double dt_s, const MotorLimits& limits) {
  stalled = false;
  if (stuck) return;
  const double max_move_m = limits.speed_mps * dt_s;
  const double error_m = target_m - rest_length_m;
  if (error_m < 0.0 && tension_N > limits.stall_tension_N) {
    stalled = true;
    return;
  }
  rest_length_m += std::clamp(error_m, -max_move_m, max_move_m);
}

}  // namespace sb::sim
