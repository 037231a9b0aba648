#pragma once
// The 24 muscles: their motors, and the forces their cables put on the endcaps.
#include <array>

#include "firmware/topology/edges.hpp"
#include "sim_hal/config/sim_config.hpp"
#include "sim_hal/physics/motor.hpp"
#include "sim_hal/physics/node_state.hpp"

namespace sb::sim {

struct Muscle {
  Motor motor;
  double length_m = 0.0;
  double length_rate_mps = 0.0;
  double tension_N = 0.0;
  bool broken = false;
};

class CableNetwork {
 public:
  explicit CableNetwork(const SimConfig& config);

  // One motor step under the tensions of the last force computation.
  void step_motors(double dt_s);
  // Measures every cable on the given node states and writes the resulting node forces.
  void compute_forces(const NodeStates& nodes, NodeForces& forces);

  void command(int cable, double target_m) { muscles_[cable].motor.command(target_m, limits_); }
  // The drive's power stage on or off (Motor::unpowered).
  void set_powered(int cable, bool powered) { muscles_[cable].motor.unpowered = !powered; }
  void break_cable(int cable);
  void stick_motor(int cable);

  const Muscle& muscle(int cable) const { return muscles_[cable]; }
  const MotorLimits& limits() const { return limits_; }

 private:
  std::array<Muscle, topo::kCables> muscles_{};
  MotorLimits limits_;
  double stiffness_N_per_m_;
  double damping_Ns_per_m_;
};

}  // namespace sb::sim
