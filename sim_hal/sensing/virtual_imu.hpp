#pragma once
// One IMU at the centre of each rod, as a strut board carries it: specific force and angular
// rate in the rod frame (sim_hal/physics/node_state.hpp, RodMotion), with white noise, a turn-on
// bias, a bias random walk and clamping at full scale (config.imu, SI units). The acceleration is
// the rod centre's velocity differenced over one physics step; a sample is taken every
// physics_steps_per_imu_sample() steps and holds until the next. Seeded per rod, so the same seed
// gives the same samples and no other consumer of randomness shifts them.
#include <array>
#include <cstdint>
#include <utility>

#include "firmware/topology/geometry.hpp"
#include "hal/imu.hpp"
#include "sim_hal/config/sim_config.hpp"
#include "sim_hal/physics/node_state.hpp"
#include "sim_hal/util/rng.hpp"

namespace sb::sim {

class VirtualImus {
 public:
  VirtualImus(const SimConfig& config, std::uint64_t seed);
  VirtualImus(const VirtualImus&) = delete;
  VirtualImus& operator=(const VirtualImus&) = delete;

  // After every physics step, with the rods' motion at its end and the time it ends.
  void after_physics_step(const RodMotions& motion, std::uint64_t stamp_us);

  // The last sample of rod `rod`'s IMU; invalid before the first.
  const hal::ImuSample& sample(int rod) const { return samples_[rod]; }
  const hal::Imu& imu(int rod) const { return views_[rod]; }
  // Ground truth, for tests and figures: the biases in the current samples.
  const std::array<double, 3>& accel_bias_mps2(int rod) const { return state_[rod].accel_bias; }
  const std::array<double, 3>& rate_bias_radps(int rod) const { return state_[rod].rate_bias; }

 private:
  class View final : public hal::Imu {
   public:
    hal::ImuSample read() const override { return *sample_; }
    const hal::ImuSample* sample_ = nullptr;
  };
  struct PerRod {
    explicit PerRod(Rng r) : rng(r) {}
    Rng rng;
    std::array<double, 3> accel_bias{};
    std::array<double, 3> rate_bias{};
    Vec3 last_velocity_mps{};
    bool has_velocity = false;
  };

  template <std::size_t... Rod>
  static std::array<PerRod, topo::kRods> make_rods(std::uint64_t seed, std::index_sequence<Rod...>);
  void take_sample(int rod, const RodMotion& motion, Vec3 accel_world_mps2, std::uint64_t stamp_us);

  ImuConfig imu_;
  double dt_s_;
  double gravity_mps2_;
  int steps_per_sample_;
  std::uint64_t steps_ = 0;
  std::array<PerRod, topo::kRods> state_;
  std::array<hal::ImuSample, topo::kRods> samples_{};
  std::array<View, topo::kRods> views_{};
};

}  // namespace sb::sim
