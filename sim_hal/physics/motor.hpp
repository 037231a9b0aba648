#pragma once
// The motor model of one muscle: it winds the cable's rest length toward the commanded target at
// a bounded speed, within the commandable range.
//
// ideal: load-independent below the stall tension, as the paper's "simple motor"; it cannot
// shorten against a tension above stall and holds any load.
// winch: a DC motor on a spool with a linear torque-speed curve. Reeling in, the speed falls from
// no_load_speed_mps at zero tension to 0 at the stall tension (and is capped by the drive's
// speed limit); above the holding tension the cable is back-driven and pays out at the curve's
// slope, whatever the command; the spool speed follows the demand with a first-order lag.
// unpowered (either model): the drive's power stage is off (a CiA 402 drive in switch on
// disabled, say), so no torque holds the spool, only the gear train: up to holding_tension_N it
// holds, above it the cable pulls the spool round and pays out at the winch curve's back-drive
// slope, no_load_speed_mps·(T − holding)/stall_tension_N; commands are ignored.
#include "sim_hal/config/sim_config.hpp"

namespace sb::sim {

// What one motor obeys, made from the config by motor_limits() (the defaults live there).
struct MotorLimits {
  MotorModel model = MotorModel::kIdeal;
  double speed_mps = 0.0;  // already multiplied by the global speed scale
  double min_rest_length_m = 0.0;
  double max_rest_length_m = 0.0;
  double stall_tension_N = 0.0;
  double no_load_speed_mps = 0.0;  // already multiplied by the global speed scale
  double holding_tension_N = 0.0;
  double lag_time_constant_s = 0.0;
};

MotorLimits motor_limits(const MotorConfig& config);

struct Motor {
  double rest_length_m = 0.0;
  double target_m = 0.0;
  double speed_mps = 0.0;    // winch: rate of change of the rest length (+ pays out), lagged
  bool stuck = false;        // fault: the rest length is frozen and commands are ignored
  bool stalled = false;      // the last step wanted to shorten but the tension was above stall
  bool back_driven = false;  // winch: the last step paid out under a tension above holding
  bool unpowered = false;    // the drive's power stage is off: only the gear holds (see above)

  // Clamps to the commandable range; ignored when stuck.
  void command(double target_rest_length_m, const MotorLimits& limits);
  // Advances the rest length by one step of dt_s under the cable's current tension.
  void step(double tension_N, double dt_s, const MotorLimits& limits);

 private:
  void step_ideal(double tension_N, double dt_s, const MotorLimits& limits);
  void step_winch(double tension_N, double dt_s, const MotorLimits& limits);
  void step_unpowered(double tension_N, double dt_s, const MotorLimits& limits);
};

}  // namespace sb::sim
