#include "sim_hal/sensing/contact_sensors.hpp"

#include <limits>

namespace sb::sim {

ContactSensors::ContactSensors(const SimConfig& config, std::uint64_t seed)
    : threshold_N_(config.contact.sensor_threshold_N),
      sphere_radius_m_(config.contact.endcap_sphere_only ? config.rod.radius_m + kSphereTolerance_m
                                                         : std::numeric_limits<double>::infinity()),
      force_noise_N_(config.contact.force_noise_N),
      flip_probability_(config.contact.noise_flip_probability),
      dropout_probability_(config.contact.dropout_probability),
      latency_periods_(config.sensor_latency_periods()),
      rng_(seed, RngStream::kContactNoise) {}

double ContactSensors::normal_draw() {
  return rng_.normal();
}

void ContactSensors::sample(std::uint64_t stamp_us) {
  Readings& now = taken_[taken_count_ % taken_.size()];
  for (int n = 0; n < topo::kNodes; ++n) {
    mean_force_N_[n] = steps_ > 0 ? force_sum_N_[n] / steps_ : 0.0;
    // Every draw happens for every reading, so the noise sequence does not depend on the physics.
    // The force noise draws only when enabled, so that configurations without it keep the flip
    // and dropout sequences they always had.
    const double noise_N = force_noise_N_ > 0.0 ? force_noise_N_ * normal_draw() : 0.0;
    const bool flip = rng_.chance(flip_probability_);
    const bool drop = rng_.chance(dropout_probability_);
    now[n].in_contact = (mean_force_N_[n] + noise_N > threshold_N_) != flip;
    now[n].valid = !drop;
    force_sum_N_[n] = 0.0;
  }
  ++taken_count_;
  steps_ = 0;
  if (taken_count_ > static_cast<std::uint64_t>(latency_periods_)) {
    reported_ = taken_[(taken_count_ - 1 - latency_periods_) % taken_.size()];
  } else {
    reported_ = Readings{};  // nothing has arrived yet: no answer
  }
  for (hal::ContactReading& r : reported_) r.stamp_us = stamp_us;
}

std::uint16_t ContactSensors::bits() const {
  std::uint16_t word = 0;
  for (int n = 0; n < topo::kNodes; ++n) {
    if (reported_[n].valid && reported_[n].in_contact)
      word = static_cast<std::uint16_t>(word | (1u << n));
  }
  return word;
}

}  // namespace sb::sim
