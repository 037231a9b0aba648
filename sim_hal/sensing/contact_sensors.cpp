#include "sim_hal/sensing/contact_sensors.hpp"

namespace sb::sim {

ContactSensors::ContactSensors(const ContactConfig& config, std::uint64_t seed)
    : threshold_N_(config.sensor_threshold_N),
      flip_probability_(config.noise_flip_probability),
      dropout_probability_(config.dropout_probability),
      rng_(seed, RngStream::kContactNoise) {}

void ContactSensors::sample(std::uint64_t stamp_us) {
  for (int n = 0; n < topo::kNodes; ++n) {
    mean_force_N_[n] = steps_ > 0 ? force_sum_N_[n] / steps_ : 0.0;
    // Both draws happen for every reading, so the noise sequence does not depend on the physics.
    const bool flip = rng_.chance(flip_probability_);
    const bool drop = rng_.chance(dropout_probability_);
    hal::ContactReading& r = readings_[n];
    r.in_contact = (mean_force_N_[n] > threshold_N_) != flip;
    r.valid = !drop;
    r.stamp_us = stamp_us;
    force_sum_N_[n] = 0.0;
  }
  steps_ = 0;
}

std::uint16_t ContactSensors::bits() const {
  std::uint16_t word = 0;
  for (int n = 0; n < topo::kNodes; ++n) {
    if (readings_[n].valid && readings_[n].in_contact)
      word = static_cast<std::uint16_t>(word | (1u << n));
  }
  return word;
}

}  // namespace sb::sim
