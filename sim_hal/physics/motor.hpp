#pragma once
// The motor model of one muscle: it winds the cable's rest length toward the commanded target at
// a bounded speed, within the commandable range, and cannot shorten against a tension above its
// stall limit. Load-independent below the stall limit, as the paper's "simple motor".

namespace sb::sim {

struct MotorLimits {
  double speed_mps = 0.2;  // already multiplied by the global speed scale
  double min_rest_length_m = 0.6;
  double max_rest_length_m = 1.1;
  double stall_tension_N = 300.0;
};

struct Motor {
  double rest_length_m = 0.0;
  double target_m = 0.0;
  bool stuck = false;    // fault: the rest length is frozen and commands are ignored
  bool stalled = false;  // the last step wanted to shorten but the tension was above stall

  // Clamps to the commandable range; ignored when stuck.
  void command(double target_rest_length_m, const MotorLimits& limits);
  // Advances the rest length by one step of dt_s under the cable's current tension.
  void step(double tension_N, double dt_s, const MotorLimits& limits);
};

}  // namespace sb::sim
