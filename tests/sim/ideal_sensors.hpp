#pragma once
// The simulator's defaults with perfect endcap sensors: no noise, flips, dropout or latency. For
// tests that measure one imperfection at a time, and for situations recorded before the sensors
// had them.
#include "sim_hal/config/sim_config.hpp"

namespace sb::sim::test {

inline SimConfig ideal_sensors() {
  SimConfig config;
  config.contact.force_noise_N = 0.0;
  config.contact.noise_flip_probability = 0.0;
  config.contact.dropout_probability = 0.0;
  config.contact.latency_s = 0.0;
  return config;
}

}  // namespace sb::sim::test
