// The virtual IMUs at the rods' centres: gravity at rest, a known spin, saturation, the seed,
// and on the settled virtual robot.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "sim_hal/sensing/virtual_imu.hpp"
#include "sim_hal/virtual_robot.hpp"

namespace sb::sim {
namespace {

// Rotation by angle about a unit axis (Rodrigues), row-major like Mat3.
Mat3 rotation(Vec3 axis, double angle) {
  const double c = std::cos(angle), s = std::sin(angle), t = 1.0 - c;
  const double x = axis.x, y = axis.y, z = axis.z;
  return {{{t * x * x + c, t * x * y - s * z, t * x * z + s * y},
           {t * x * y + s * z, t * y * y + c, t * y * z - s * x},
           {t * x * z - s * y, t * y * z + s * x, t * z * z + c}}};
}
double axis_of(Vec3 v, int a) {
  return a == 0 ? v.x : (a == 1 ? v.y : v.z);
}

// Six rods, each tilted its own way.
RodMotions tilted_rods() {
  RodMotions m{};
  for (int rod = 0; rod < topo::kRods; ++rod) {
    const Vec3 axis = (1.0 / std::sqrt(3.0)) * Vec3{1.0, rod % 2 == 0 ? 1.0 : -1.0, 1.0};
    m[rod].world_from_rod = rotation(axis, 0.4 + 0.9 * rod);
  }
  return m;
}

SimConfig without_bias() {
  SimConfig c;
  c.imu.accel_bias_mps2 = 0.0;
  c.imu.rate_bias_radps = 0.0;
  c.imu.accel_bias_walk_mps2_per_sqrt_s = 0.0;
  c.imu.rate_bias_walk_radps_per_sqrt_s = 0.0;
  return c;
}

double accel_sigma(const SimConfig& c) {
  return c.imu.accel_noise_density_mps2_per_sqrt_hz * std::sqrt(c.imu.output_rate_hz);
}
double rate_sigma(const SimConfig& c) {
  return c.imu.rate_noise_density_radps_per_sqrt_hz * std::sqrt(c.imu.output_rate_hz);
}

struct Stats {
  std::array<double, 3> mean{};
  std::array<double, 3> sd{};
};

// Runs `steps` physics steps of `motion_at(step)` and collects one rod's samples.
template <class MotionAt>
std::vector<hal::ImuSample> run(VirtualImus& imus, int rod, int steps, MotionAt motion_at) {
  std::vector<hal::ImuSample> out;
  std::uint64_t last_stamp = 0;
  for (int k = 1; k <= steps; ++k) {
    imus.after_physics_step(motion_at(k), static_cast<std::uint64_t>(k) * 1000u);
    const hal::ImuSample& s = imus.sample(rod);
    if (s.valid && s.stamp_us != last_stamp) {
      out.push_back(s);
      last_stamp = s.stamp_us;
    }
  }
  return out;
}

Stats stats(const std::vector<hal::ImuSample>& samples, bool accel) {
  Stats st;
  for (const auto& s : samples) {
    for (int a = 0; a < 3; ++a) st.mean[a] += (accel ? s.accel_mps2[a] : s.rate_radps[a]);
  }
  for (double& m : st.mean) m /= static_cast<double>(samples.size());
  for (const auto& s : samples) {
    for (int a = 0; a < 3; ++a) {
      const double d = (accel ? s.accel_mps2[a] : s.rate_radps[a]) - st.mean[a];
      st.sd[a] += d * d;
    }
  }
  for (double& v : st.sd) v = std::sqrt(v / static_cast<double>(samples.size() - 1));
  return st;
}

TEST(VirtualImu, AtRestReadsGravityInTheRodFrameWithinTheNoise) {
  const SimConfig config = without_bias();
  const RodMotions rest = tilted_rods();
  for (int rod = 0; rod < topo::kRods; ++rod) {
    VirtualImus one(config, 7);
    const auto samples = run(one, rod, 10'000, [&](int) { return rest; });
    ASSERT_EQ(samples.size(), 2000u) << "200 Hz for 10 s";
    const Vec3 up_g = transpose_times(rest[rod].world_from_rod, {0.0, 0.0, config.gravity_mps2});
    const Stats st = stats(samples, true);
    const double sigma = accel_sigma(config);
    for (int a = 0; a < 3; ++a) {
      EXPECT_NEAR(st.mean[a], axis_of(up_g, a), 5 * sigma / std::sqrt(2000.0)) << rod << "/" << a;
      EXPECT_NEAR(st.sd[a], sigma, 0.1 * sigma);
    }
    const Stats gyro = stats(samples, false);
    for (int a = 0; a < 3; ++a) {
      EXPECT_NEAR(gyro.mean[a], 0.0, 5 * rate_sigma(config) / std::sqrt(2000.0));
      EXPECT_NEAR(gyro.sd[a], rate_sigma(config), 0.1 * rate_sigma(config));
    }
  }
}

TEST(VirtualImu, TheDefaultBiasIsWhatTheSamplesAreOffBy) {
  const SimConfig config;  // the data sheet's bias and drift
  VirtualImus imus(config, 3);
  const RodMotions rest = tilted_rods();
  const auto samples = run(imus, 2, 2'000, [&](int) { return rest; });
  const Vec3 up_g = transpose_times(rest[2].world_from_rod, {0.0, 0.0, config.gravity_mps2});
  const Stats st = stats(samples, true);
  const Stats gyro = stats(samples, false);
  // Within 5σ of the mean of 400 samples; 2 s of drift moves the bias by ~1.4 mg and
  // ~1.4e-6 rad/s (1σ), well inside that.
  const double n = static_cast<double>(samples.size());
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(st.mean[a] - axis_of(up_g, a), imus.accel_bias_mps2(2)[a],
                5 * accel_sigma(config) / std::sqrt(n) + 0.002);
    EXPECT_NEAR(gyro.mean[a], imus.rate_bias_radps(2)[a], 5 * rate_sigma(config) / std::sqrt(n));
  }
  // The biases are drawn at the data sheet's scale, not zero.
  double accel_bias_sum = 0, rate_bias_sum = 0;
  for (int rod = 0; rod < topo::kRods; ++rod) {
    for (int a = 0; a < 3; ++a) {
      accel_bias_sum += std::fabs(imus.accel_bias_mps2(rod)[a]);
      rate_bias_sum += std::fabs(imus.rate_bias_radps(rod)[a]);
    }
  }
  EXPECT_GT(accel_bias_sum / 18, 0.2 * config.imu.accel_bias_mps2);
  EXPECT_LT(accel_bias_sum / 18, 3.0 * config.imu.accel_bias_mps2);
  EXPECT_GT(rate_bias_sum / 18, 0.2 * config.imu.rate_bias_radps);
  EXPECT_LT(rate_bias_sum / 18, 3.0 * config.imu.rate_bias_radps);
}

TEST(VirtualImu, ARodSpunAtAKnownRateReadsThatRate) {
  const SimConfig config = without_bias();
  const RodMotions start = tilted_rods();
  // Rod 1 spins about its own axis (rod frame z) at 2 rad/s, rod 4 about the world vertical at
  // -0.7 rad/s; the rod's orientation turns with it, its centre stays put.
  struct Spin {
    int rod;
    bool about_vertical;
    double rate_radps;
  };
  for (const Spin spin : {Spin{1, false, 2.0}, Spin{4, true, -0.7}}) {
    const int rod = spin.rod;
    const bool spin_world_axis = spin.about_vertical;
    const double rate = spin.rate_radps;
    VirtualImus imus(config, 11);
    const Mat3 r0 = start[rod].world_from_rod;
    const Vec3 axis = spin_world_axis ? Vec3{0.0, 0.0, 1.0} : Vec3{r0[0][2], r0[1][2], r0[2][2]};
    const auto samples = run(imus, rod, 5'000, [&](int k) {
      RodMotions m = start;
      m[rod].world_from_rod = rotation(axis, rate * k * config.physics_dt_s) * r0;
      m[rod].angular_velocity_radps = rate * axis;
      return m;
    });
    const Vec3 expected =
        transpose_times(r0, rate * axis);  // constant: the axis is fixed in both frames
    const Stats gyro = stats(samples, false);
    for (int a = 0; a < 3; ++a) {
      EXPECT_NEAR(gyro.mean[a], axis_of(expected, a), 5 * rate_sigma(config) / std::sqrt(1000.0))
          << rod << "/" << a;
    }
    if (!spin_world_axis) {
      EXPECT_NEAR(gyro.mean[2], rate, 1e-3) << "a spin about the rod reads on the rod's z";
    }
  }
}

TEST(VirtualImu, AnAcceleratedRodReadsItsAccelerationPlusGravity) {
  const SimConfig config = without_bias();
  VirtualImus imus(config, 5);
  const RodMotions start = tilted_rods();
  const Vec3 accel{1.5, -0.5, 2.0};
  const auto samples = run(imus, 0, 2'000, [&](int k) {
    RodMotions m = start;
    m[0].centre_velocity_mps = (k * config.physics_dt_s) * accel;
    return m;
  });
  const Vec3 expected =
      transpose_times(start[0].world_from_rod, accel + Vec3{0.0, 0.0, config.gravity_mps2});
  const Stats st = stats(samples, true);
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(st.mean[a], axis_of(expected, a), 0.01);
}

TEST(VirtualImu, ReadingsBeyondFullScaleClamp) {
  const SimConfig config;
  VirtualImus imus(config, 9);
  RodMotions m = tilted_rods();
  m[3].world_from_rod = {{{1.0, 0.0, 0.0}, {0.0, 1.0, 0.0}, {0.0, 0.0, 1.0}}};
  const auto samples = run(imus, 3, 200, [&](int k) {
    m[3].angular_velocity_radps = {100.0, -100.0, 0.0};
    m[3].centre_velocity_mps = {0.0, 0.0, -1.0 * k};  // 1000 m/s² downwards
    return m;
  });
  ASSERT_FALSE(samples.empty());
  for (const auto& s : samples) {
    EXPECT_EQ(s.rate_radps[0], static_cast<float>(config.imu.rate_range_radps));
    EXPECT_EQ(s.rate_radps[1], static_cast<float>(-config.imu.rate_range_radps));
    EXPECT_LT(std::fabs(s.rate_radps[2]), 0.1f);
    EXPECT_EQ(s.accel_mps2[2], static_cast<float>(-config.imu.accel_range_mps2));
  }
}

TEST(VirtualImu, SameSeedSameSamplesAndEachRodItsOwnStream) {
  const SimConfig config;
  const RodMotions rest = tilted_rods();
  VirtualImus a(config, 42);
  VirtualImus b(config, 42);
  VirtualImus c(config, 43);
  bool seed_matters = false;
  bool rods_differ = false;
  for (int k = 1; k <= 500; ++k) {
    const auto stamp_us = static_cast<std::uint64_t>(k) * 1000u;
    a.after_physics_step(rest, stamp_us);
    b.after_physics_step(rest, stamp_us);
    c.after_physics_step(rest, stamp_us);
    for (int rod = 0; rod < topo::kRods; ++rod) {
      for (int ax = 0; ax < 3; ++ax) {
        ASSERT_EQ(a.sample(rod).accel_mps2[ax], b.sample(rod).accel_mps2[ax]);
        ASSERT_EQ(a.sample(rod).rate_radps[ax], b.sample(rod).rate_radps[ax]);
        seed_matters |= a.sample(rod).rate_radps[ax] != c.sample(rod).rate_radps[ax];
      }
    }
    rods_differ |= a.sample(0).rate_radps[0] != a.sample(1).rate_radps[0];
  }
  EXPECT_TRUE(seed_matters);
  EXPECT_TRUE(rods_differ);
}

TEST(VirtualImu, SamplesAtTheOutputRateStampedWhenTaken) {
  SimConfig config;
  config.imu.output_rate_hz = 250.0;
  VirtualImus imus(config, 1);
  const RodMotions rest = tilted_rods();
  EXPECT_FALSE(imus.imu(0).read().valid) << "nothing before the first sample";
  for (int k = 1; k <= 3; ++k) imus.after_physics_step(rest, static_cast<std::uint64_t>(k) * 1000u);
  EXPECT_FALSE(imus.imu(0).read().valid);
  imus.after_physics_step(rest, 4000u);
  const hal::ImuSample s = imus.imu(0).read();
  EXPECT_TRUE(s.valid);
  EXPECT_EQ(s.stamp_us, 4000u);
  for (int k = 5; k <= 7; ++k) imus.after_physics_step(rest, static_cast<std::uint64_t>(k) * 1000u);
  EXPECT_EQ(imus.imu(0).read().stamp_us, 4000u) << "held until the next";
  imus.after_physics_step(rest, 8000u);
  EXPECT_EQ(imus.imu(0).read().stamp_us, 8000u);

  config.imu.output_rate_hz = 300.0;  // 3.33 physics steps
  EXPECT_THROW(validate(config), ConfigError);
  config.imu.output_rate_hz = 200.0;
  config.imu.rate_range_radps = 0.0;
  EXPECT_THROW(validate(config), ConfigError);
}

TEST(VirtualImu, OnTheSettledRobotEachRodReadsGravityAlongItsAxis) {
  SimConfig config = without_bias();
  config.start.face_down = 4;
  VirtualRobot robot(config, 1);
  EXPECT_FALSE(robot.imu(0).read().valid) << "off until enabled";
  ASSERT_TRUE(robot.settle(30.0));
  robot.enable_imus();
  std::array<std::vector<hal::ImuSample>, topo::kRods> samples;
  for (int period = 0; period < 50; ++period) {
    robot.step_control_period();  // 10 ms: two samples, one read (a board at 100 Hz)
    for (int rod = 0; rod < topo::kRods; ++rod) samples[rod].push_back(robot.imu(rod).read());
  }
  for (int rod = 0; rod < topo::kRods; ++rod) {
    const Vec3 along = robot.node_position(2 * rod + 1) - robot.node_position(2 * rod);
    const double up_along = config.gravity_mps2 * along.z / norm(along);
    const Stats st = stats(samples[rod], true);
    const double magnitude = std::hypot(st.mean[0], st.mean[1], st.mean[2]);
    EXPECT_NEAR(magnitude, config.gravity_mps2, 0.02) << "rod " << rod;
    EXPECT_NEAR(st.mean[2], up_along, 0.02) << "rod " << rod;
    const Stats gyro = stats(samples[rod], false);
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(gyro.mean[a], 0.0, 0.005) << "rod " << rod;
  }
}

}  // namespace
}  // namespace sb::sim
