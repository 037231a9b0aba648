#include "sim_hal/sensing/virtual_imu.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

namespace sb::sim {
namespace {

std::array<double, 3> as_array(Vec3 v) {
  return {v.x, v.y, v.z};
}

}  // namespace

template <std::size_t... Rod>
std::array<VirtualImus::PerRod, topo::kRods> VirtualImus::make_rods(std::uint64_t seed,
                                                                    std::index_sequence<Rod...>) {
  return {PerRod(Rng(mix_seed(seed, Rod), RngStream::kImu))...};
}

VirtualImus::VirtualImus(const SimConfig& config, std::uint64_t seed)
    : imu_(config.imu),
      dt_s_(config.physics_dt_s),
      gravity_mps2_(config.gravity_mps2),
      steps_per_sample_(config.physics_steps_per_imu_sample()),
      state_(make_rods(seed, std::make_index_sequence<topo::kRods>{})) {
  for (int rod = 0; rod < topo::kRods; ++rod) {
    views_[rod].sample_ = &samples_[rod];
    PerRod& s = state_[rod];
    for (double& b : s.accel_bias) b = imu_.accel_bias_mps2 * s.rng.normal();
    for (double& b : s.rate_bias) b = imu_.rate_bias_radps * s.rng.normal();
  }
}

void VirtualImus::after_physics_step(const RodMotions& motion, std::uint64_t stamp_us) {
  ++steps_;
  const bool sample_now = steps_ % static_cast<std::uint64_t>(steps_per_sample_) == 0;
  for (int rod = 0; rod < topo::kRods; ++rod) {
    PerRod& s = state_[rod];
    const Vec3 v = motion[rod].centre_velocity_mps;
    // Before the first difference the rod is taken to be unaccelerated.
    const Vec3 accel = s.has_velocity ? (1.0 / dt_s_) * (v - s.last_velocity_mps) : Vec3{};
    s.last_velocity_mps = v;
    s.has_velocity = true;
    if (sample_now) take_sample(rod, motion[rod], accel, stamp_us);
  }
}

void VirtualImus::take_sample(int rod, const RodMotion& motion, Vec3 accel_world_mps2,
                              std::uint64_t stamp_us) {
  PerRod& s = state_[rod];
  const double rate_hz = 1.0 / (dt_s_ * steps_per_sample_);
  const double accel_sigma = imu_.accel_noise_density_mps2_per_sqrt_hz * std::sqrt(rate_hz);
  const double rate_sigma = imu_.rate_noise_density_radps_per_sqrt_hz * std::sqrt(rate_hz);
  const double sqrt_period = std::sqrt(1.0 / rate_hz);
  // An accelerometer measures everything but gravity: at rest it reads g upwards.
  const Vec3 specific_world = accel_world_mps2 - Vec3{0.0, 0.0, -gravity_mps2_};
  const auto f = as_array(transpose_times(motion.world_from_rod, specific_world));
  const auto w = as_array(transpose_times(motion.world_from_rod, motion.angular_velocity_radps));
  hal::ImuSample& out = samples_[rod];
  // Every draw happens for every sample in one order, so the sequence depends on the seed alone.
  for (std::size_t a = 0; a < 3; ++a) {
    const double accel = f[a] + s.accel_bias[a] + accel_sigma * s.rng.normal();
    const double rate = w[a] + s.rate_bias[a] + rate_sigma * s.rng.normal();
    out.accel_mps2[a] =
        static_cast<float>(std::clamp(accel, -imu_.accel_range_mps2, imu_.accel_range_mps2));
    out.rate_radps[a] =
        static_cast<float>(std::clamp(rate, -imu_.rate_range_radps, imu_.rate_range_radps));
  }
  for (std::size_t a = 0; a < 3; ++a) {
    s.accel_bias[a] += imu_.accel_bias_walk_mps2_per_sqrt_s * sqrt_period * s.rng.normal();
    s.rate_bias[a] += imu_.rate_bias_walk_radps_per_sqrt_s * sqrt_period * s.rng.normal();
  }
  out.stamp_us = stamp_us;
  out.valid = true;
}

}  // namespace sb::sim
