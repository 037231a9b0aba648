#pragma once
// The 12 endcap contact sensors. Each physics step adds the normal force of every ground contact
// point to its endcap (only points on the endcap sphere when contact.endcap_sphere_only); at the
// control rate the mean force over the period, plus optional Gaussian noise, is compared with the
// threshold, then the optional seeded faults are applied: a bit flip or no answer (dropout). A
// reading is reported contact.latency_s after it was taken, stamped with the time it is reported:
// a board cannot tell a late reading from a fresh one.
#include <array>
#include <cstdint>

#include "firmware/topology/geometry.hpp"
#include "hal/endcap_sensor.hpp"
#include "sim_hal/config/sim_config.hpp"
#include "sim_hal/util/rng.hpp"

namespace sb::sim {

class ContactSensors {
 public:
  // A contact point counts as on the endcap sphere up to this far beyond one rod radius from the
  // node: Bullet places points within about a millimetre of the surface.
  static constexpr double kSphereTolerance_m = 0.001;

  ContactSensors(const SimConfig& config, std::uint64_t seed);

  void add_force(int node, double normal_force_N, double from_node_m) {
    if (from_node_m <= sphere_radius_m_) force_sum_N_[node] += normal_force_N;
  }
  void end_physics_step() { ++steps_; }
  // Turns the period's forces into readings, reports the one taken latency periods ago stamped
  // stamp_us, and starts a new period.
  void sample(std::uint64_t stamp_us);

  const hal::ContactReading& reading(int node) const { return reported_[node]; }
  // Bit n set when endcap n reads a valid contact.
  std::uint16_t bits() const;
  // Ground truth of the last period: no noise, no latency.
  double mean_force_N(int node) const { return mean_force_N_[node]; }

 private:
  using Readings = std::array<hal::ContactReading, topo::kNodes>;

  double normal_draw();

  double threshold_N_;
  double sphere_radius_m_;
  double force_noise_N_;
  double flip_probability_;
  double dropout_probability_;
  int latency_periods_;
  Rng rng_;
  int steps_ = 0;
  std::array<double, topo::kNodes> force_sum_N_{};
  std::array<double, topo::kNodes> mean_force_N_{};
  // Readings taken in the last latency_periods_ + 1 periods, newest at taken_count_ − 1.
  std::array<Readings, kMaxSensorLatencyPeriods + 1> taken_{};
  std::uint64_t taken_count_ = 0;
  Readings reported_{};
};

}  // namespace sb::sim
