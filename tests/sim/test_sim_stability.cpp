// A minute of random commands within bounds never produces NaN or unphysical speeds.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

#include "firmware/topology/geometry.hpp"
#include "sim_hal/virtual_robot.hpp"

namespace sb::sim {
namespace {

class SimStability : public ::testing::TestWithParam<TerrainKind> {};

TEST_P(SimStability, SixtySeconds) {
  SimConfig config;
  config.terrain.kind = GetParam();
  config.terrain.hills.extent_m = 60.0;
  VirtualRobot robot(config, 3);
  std::mt19937_64 rng(2024);
  std::uniform_real_distribution<double> length(config.motor.min_rest_length_m,
                                                config.motor.max_rest_length_m);
  std::uniform_real_distribution<double> hold_s(0.5, 2.0);
  double next_change_s = 0.0;
  double fastest_mps = 0.0;
  while (robot.time_s() < 60.0) {
    if (robot.time_s() >= next_change_s) {
      for (int c = 0; c < topo::kCables; ++c) robot.command_rest_length(c, length(rng));
      next_change_s += hold_s(rng);
    }
    robot.step_control_period();
    for (int n = 0; n < topo::kNodes; ++n) {
      const Vec3 p = robot.node_position(n);
      const double speed = norm(robot.node_velocity(n));
      ASSERT_TRUE(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z))
          << "t = " << robot.time_s();
      ASSERT_TRUE(std::isfinite(speed));
      fastest_mps = std::max(fastest_mps, speed);
    }
    for (int c = 0; c < topo::kCables; ++c) {
      const CableState s = robot.cable(c);
      ASSERT_TRUE(std::isfinite(s.tension_N) && s.tension_N >= 0.0);
      ASSERT_GE(s.rest_length_m, config.motor.min_rest_length_m - 1e-12);
      ASSERT_LE(s.rest_length_m, config.motor.max_rest_length_m + 1e-12);
      ASSERT_LT(s.length_m, config.rod.length_m * 1.5) << "cable " << c << " torn apart";
    }
    // Never sinks into the ground.
    for (int n = 0; n < topo::kNodes; ++n) {
      const Vec3 p = robot.node_position(n);
      ASSERT_GT(p.z - robot.terrain_height(p.x, p.y), 0.0) << "endcap " << n;
    }
  }
  EXPECT_LT(fastest_mps, 10.0);
  RecordProperty("fastest_endcap_mps", std::to_string(fastest_mps));
}

INSTANTIATE_TEST_SUITE_P(Sim, SimStability,
                         ::testing::Values(TerrainKind::kFlat, TerrainKind::kIncline,
                                           TerrainKind::kHills),
                         [](const ::testing::TestParamInfo<TerrainKind>& p) {
                           return std::string(terrain_kind_name(p.param));
                         });

}  // namespace
}  // namespace sb::sim
