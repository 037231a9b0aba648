#include "sim_hal/physics/cable_network.hpp"

#include "sim_hal/physics/cable_law.hpp"

namespace sb::sim {

CableNetwork::CableNetwork(const SimConfig& config)
    : limits_(motor_limits(config.motor)),
      stiffness_N_per_m_(config.cable.stiffness_N_per_m),
      damping_Ns_per_m_(config.cable.damping_Ns_per_m) {
  const double l0 = config.initial_rest_length_m();
  for (Muscle& m : muscles_) {
    m.motor.rest_length_m = l0;
    m.motor.target_m = l0;
  }
}

void CableNetwork::step_motors(double dt_s) {
  for (Muscle& m : muscles_) m.motor.step(m.tension_N, dt_s, limits_);
}

void CableNetwork::compute_forces(const NodeStates& nodes, NodeForces& forces) {
  forces.fill(Vec3{});
  for (int c = 0; c < topo::kCables; ++c) {
    Muscle& m = muscles_[c];
    const int a = topo::kCableEdges[c].a;
    const int b = topo::kCableEdges[c].b;
    const Vec3 span = nodes.position_m[b] - nodes.position_m[a];
    m.length_m = norm(span);
    const Vec3 along = (1.0 / m.length_m) * span;
    m.length_rate_mps = dot(nodes.velocity_mps[b] - nodes.velocity_mps[a], along);
    if (m.broken) {
      m.tension_N = 0.0;
      continue;
    }
    m.tension_N = cable_tension_N(m.length_m, m.motor.rest_length_m, m.length_rate_mps,
                                  stiffness_N_per_m_, damping_Ns_per_m_);
    const Vec3 pull = m.tension_N * along;
    forces[a] += pull;
    forces[b] -= pull;
  }
}

void CableNetwork::break_cable(int cable) {
  muscles_[cable].broken = true;
  muscles_[cable].tension_N = 0.0;
}

void CableNetwork::stick_motor(int cable) {
  Motor& motor = muscles_[cable].motor;
  motor.stuck = true;
  motor.target_m = motor.rest_length_m;
}

}  // namespace sb::sim
