#pragma once
// The 12 endcap contact sensors. Each physics step adds the normal force of every ground contact
// point to its endcap; at the control rate the mean force over the period is compared with the
// threshold, then the optional seeded faults are applied: a bit flip (noise) or no answer
// (dropout).
#include <array>
#include <cstdint>

#include "firmware/topology/geometry.hpp"
#include "hal/endcap_sensor.hpp"
#include "sim_hal/config/sim_config.hpp"
#include "sim_hal/util/rng.hpp"

namespace sb::sim {

class ContactSensors {
 public:
  ContactSensors(const ContactConfig& config, std::uint64_t seed);

  void add_force(int node, double normal_force_N) { force_sum_N_[node] += normal_force_N; }
  void end_physics_step() { ++steps_; }
  // Turns the period's forces into readings stamped stamp_us and starts a new period.
  void sample(std::uint64_t stamp_us);

  const hal::ContactReading& reading(int node) const { return readings_[node]; }
  // Bit n set when endcap n reads a valid contact.
  std::uint16_t bits() const;
  double mean_force_N(int node) const { return mean_force_N_[node]; }

 private:
  double threshold_N_;
  double flip_probability_;
  double dropout_probability_;
  Rng rng_;
  int steps_ = 0;
  std::array<double, topo::kNodes> force_sum_N_{};
  std::array<double, topo::kNodes> mean_force_N_{};
  std::array<hal::ContactReading, topo::kNodes> readings_{};
};

}  // namespace sb::sim
