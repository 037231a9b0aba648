#include "sim_hal/physics/motor.hpp"

#include <algorithm>
#include <cmath>

namespace sb::sim {

MotorLimits motor_limits(const MotorConfig& c) {
  return {c.model,
          c.speed_mps * c.speed_scale,
          c.min_rest_length_m,
          c.max_rest_length_m,
          c.stall_tension_N,
          c.no_load_speed_mps * c.speed_scale,
          c.holding_tension_N,
          c.lag_time_constant_s};
}

void Motor::command(double target_rest_length_m, const MotorLimits& limits) {
  if (stuck) return;
  target_m = std::clamp(target_rest_length_m, limits.min_rest_length_m, limits.max_rest_length_m);
}

void Motor::step(double tension_N, double dt_s, const MotorLimits& limits) {
  stalled = false;
  back_driven = false;
  if (stuck) {
    speed_mps = 0.0;
    return;
  }
  if (unpowered) {
    step_unpowered(tension_N, dt_s, limits);
  } else if (limits.model == MotorModel::kWinch) {
    step_winch(tension_N, dt_s, limits);
  } else {
    step_ideal(tension_N, dt_s, limits);
  }
}

void Motor::step_ideal(double tension_N, double dt_s, const MotorLimits& limits) {
  const double max_move_m = limits.speed_mps * dt_s;
  const double error_m = target_m - rest_length_m;
  if (error_m < 0.0 && tension_N > limits.stall_tension_N) {
    stalled = true;
    return;
  }
  rest_length_m += std::clamp(error_m, -max_move_m, max_move_m);
}

void Motor::step_unpowered(double tension_N, double dt_s, const MotorLimits& limits) {
  // Nothing drives the spool: it moves only when the cable pulls harder than the gear holds, and
  // then as fast as the winch's back-drive slope lets it (no lag: there is no drive to follow).
  speed_mps = 0.0;
  if (tension_N > limits.holding_tension_N && limits.stall_tension_N > 0.0) {
    back_driven = true;
    speed_mps =
        limits.no_load_speed_mps / limits.stall_tension_N * (tension_N - limits.holding_tension_N);
    const double before_m = rest_length_m;
    rest_length_m = std::min(rest_length_m + speed_mps * dt_s, limits.max_rest_length_m);
    speed_mps = (rest_length_m - before_m) / dt_s;
  }
  // Powered again, the drive starts from where the cable is, not from its old target.
  target_m = rest_length_m;
}

void Motor::step_winch(double tension_N, double dt_s, const MotorLimits& limits) {
  const double error_m = target_m - rest_length_m;
  // The drive's demand: reach the target within this step, at most at its speed limit.
  double demand_mps = std::clamp(error_m / dt_s, -limits.speed_mps, limits.speed_mps);
  // Per newton of tension the curve loses no_load/stall of speed, in either quadrant.
  const double slope_mps_per_N = limits.no_load_speed_mps / limits.stall_tension_N;
  if (tension_N > limits.holding_tension_N) {
    back_driven = true;
    demand_mps = std::max(demand_mps, slope_mps_per_N * (tension_N - limits.holding_tension_N));
  } else if (demand_mps < 0.0) {
    const double reel_in_mps =
        std::max(0.0, limits.no_load_speed_mps - slope_mps_per_N * tension_N);
    stalled = reel_in_mps < -demand_mps && tension_N >= limits.stall_tension_N;
    demand_mps = std::max(demand_mps, -reel_in_mps);
  }
  // Exact discrete first-order lag, so the time constant does not depend on the step.
  const double follow =
      limits.lag_time_constant_s > 0.0 ? 1.0 - std::exp(-dt_s / limits.lag_time_constant_s) : 1.0;
  speed_mps += follow * (demand_mps - speed_mps);
  double move_m = speed_mps * dt_s;
  // The drive stops at its target rather than overshooting with the lagging spool; a back-driven
  // spool is not the drive's to stop.
  if (!back_driven && error_m != 0.0 && move_m * error_m > 0.0 &&
      std::abs(move_m) > std::abs(error_m)) {
    move_m = error_m;
    speed_mps = move_m / dt_s;
  }
  const double before_m = rest_length_m;
  rest_length_m =
      std::clamp(rest_length_m + move_m, limits.min_rest_length_m, limits.max_rest_length_m);
  if (rest_length_m != before_m + move_m) speed_mps = (rest_length_m - before_m) / dt_s;
}

}  // namespace sb::sim
