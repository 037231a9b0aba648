// Same config and seed, same trajectory, bit for bit; the seed reaches the sensor noise.
#include <gtest/gtest.h>

#include <bit>
#include <cstdint>
#include <cstring>
#include <random>
#include <vector>

#include "firmware/topology/geometry.hpp"
#include "sim_hal/episode/episode.hpp"
#include "sim_hal/virtual_robot.hpp"

namespace sb::sim {
namespace {

struct Trajectory {
  std::vector<double> positions;  // every node, every control period
  std::vector<std::uint16_t> contacts;
};

Trajectory run(const SimConfig& config, std::uint64_t seed, double duration_s) {
  VirtualRobot robot(config, seed);
  std::mt19937 commands(12345);  // the same command sequence for every run
  std::uniform_real_distribution<double> length(0.6, 1.1);
  Trajectory out;
  const int periods = static_cast<int>(duration_s * config.control_rate_hz);
  for (int k = 0; k < periods; ++k) {
    if (k % 50 == 0) {
      for (int c = 0; c < topo::kCables; ++c) robot.command_rest_length(c, length(commands));
    }
    robot.step_control_period();
    for (int n = 0; n < topo::kNodes; ++n) {
      const Vec3 p = robot.node_position(n);
      out.positions.insert(out.positions.end(), {p.x, p.y, p.z});
    }
    out.contacts.push_back(robot.contact_bits());
  }
  return out;
}

bool bit_identical(Vec3 a, Vec3 b) {
  return std::bit_cast<std::uint64_t>(a.x) == std::bit_cast<std::uint64_t>(b.x) &&
         std::bit_cast<std::uint64_t>(a.y) == std::bit_cast<std::uint64_t>(b.y) &&
         std::bit_cast<std::uint64_t>(a.z) == std::bit_cast<std::uint64_t>(b.z);
}

bool bit_identical(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

SimConfig noisy_config() {
  SimConfig config;
  config.contact.noise_flip_probability = 0.05;
  config.contact.dropout_probability = 0.02;
  return config;
}

TEST(SimDeterminism, SameSeedGivesBitIdenticalTrajectories) {
  const Trajectory a = run(noisy_config(), 42, 10.0);
  const Trajectory b = run(noisy_config(), 42, 10.0);
  EXPECT_TRUE(bit_identical(a.positions, b.positions));
  EXPECT_EQ(a.contacts, b.contacts);
}

// Every model added for issue 10 at once: rod-rod contact (default), the lagging winch, endcap
// masses, force noise, latency and endcap-sphere detection.
SimConfig every_model_config() {
  SimConfig config = noisy_config();
  config.motor.model = MotorModel::kWinch;
  config.motor.lag_time_constant_s = 0.02;
  config.motor.holding_tension_N = 350.0;
  config.rod.endcap_mass_share = 0.4;
  config.contact.force_noise_N = 3.0;
  config.contact.latency_s = 0.02;
  config.contact.endcap_sphere_only = true;
  return config;
}

TEST(SimDeterminism, EveryModelTogetherIsBitIdenticalForTheSameSeed) {
  const Trajectory a = run(every_model_config(), 7, 10.0);
  const Trajectory b = run(every_model_config(), 7, 10.0);
  EXPECT_TRUE(bit_identical(a.positions, b.positions));
  EXPECT_EQ(a.contacts, b.contacts);
  EXPECT_FALSE(bit_identical(a.positions, run(noisy_config(), 7, 10.0).positions));
}

TEST(SimDeterminism, TwoRobotsInOneProcessDoNotInterfere) {
  // Interleaved stepping: no hidden global state couples two worlds.
  VirtualRobot a(noisy_config(), 42);
  VirtualRobot b(noisy_config(), 42);
  for (int k = 0; k < 300; ++k) {
    if (k == 100) {
      a.command_rest_length(3, 0.7);
      b.command_rest_length(3, 0.7);
    }
    a.step_control_period();
    b.step_control_period();
  }
  for (int n = 0; n < topo::kNodes; ++n) {
    const Vec3 pa = a.node_position(n);
    const Vec3 pb = b.node_position(n);
    EXPECT_TRUE(bit_identical(pa, pb)) << "node " << n;
  }
}

TEST(SimDeterminism, DifferentSeedChangesTheNoiseNotThePhysics) {
  const Trajectory a = run(noisy_config(), 1, 5.0);
  const Trajectory b = run(noisy_config(), 2, 5.0);
  EXPECT_NE(a.contacts, b.contacts);
  // The seed only drives the sensor noise: with open-loop commands the bodies move the same.
  EXPECT_TRUE(bit_identical(a.positions, b.positions));
}

TEST(SimDeterminism, EpisodesArePureFunctionsOfConfigAndSeed) {
  const EpisodeSummary a = run_episode(SimConfig{}, 5, 5.0);
  const EpisodeSummary b = run_episode(SimConfig{}, 5, 5.0);
  EXPECT_TRUE(bit_identical(a.final_com_m, b.final_com_m));
  EXPECT_EQ(a.max_tension_N, b.max_tension_N);
  EXPECT_EQ(a.mean_tension_N, b.mean_tension_N);
  const EpisodeSummary c = run_episode(SimConfig{}, 6, 5.0);  // other commands
  EXPECT_NE(a.final_com_m, c.final_com_m);
}

}  // namespace
}  // namespace sb::sim
