// Configured faults: a broken cable carries nothing, a stuck motor ignores commands, an impulse
// changes the centre-of-mass velocity by impulse / total mass.
#include <gtest/gtest.h>

#include <cmath>

#include "firmware/topology/geometry.hpp"
#include "sim_hal/virtual_robot.hpp"

namespace sb::sim {
namespace {

TEST(SimFaults, BrokenCableCarriesNoForce) {
  SimConfig config;
  config.faults.broken_cables.push_back({5, 0.5});
  VirtualRobot robot(config, 1);
  VirtualRobot intact(SimConfig{}, 1);
  for (int k = 0; k < 49; ++k) {
    robot.step_control_period();
    intact.step_control_period();
  }
  EXPECT_FALSE(robot.cable(5).broken);
  EXPECT_GT(robot.cable(5).tension_N, 0.0);
  for (int k = 0; k < 200; ++k) {
    robot.step_control_period();
    intact.step_control_period();
    const CableState s = robot.cable(5);
    EXPECT_TRUE(s.broken);
    EXPECT_EQ(s.tension_N, 0.0);
  }
  // Stretched beyond its rest length, yet no tension: the force is gone, and the shape shows it.
  EXPECT_GT(robot.cable(5).length_m, robot.cable(5).rest_length_m);
  EXPECT_GT(robot.cable(5).length_m - intact.cable(5).length_m, 0.01);
}

TEST(SimFaults, StuckMotorIgnoresCommands) {
  SimConfig config;
  config.faults.stuck_motors.push_back({3, 0.2});
  VirtualRobot robot(config, 1);
  robot.command_rest_length(3, 0.8);  // moving when it sticks
  robot.command_rest_length(4, 0.8);
  for (int k = 0; k < 20; ++k) robot.step_control_period();
  const double frozen_m = robot.cable(3).rest_length_m;
  EXPECT_TRUE(robot.cable(3).stuck);
  EXPECT_LT(frozen_m, config.initial_rest_length_m());  // it did move until 0.2 s
  robot.command_rest_length(3, 1.05);
  robot.command_rest_length(4, 1.05);
  for (int k = 0; k < 200; ++k) robot.step_control_period();
  EXPECT_EQ(robot.cable(3).rest_length_m, frozen_m);
  EXPECT_DOUBLE_EQ(robot.cable(4).rest_length_m, 1.05);
  EXPECT_FALSE(robot.cable(4).stuck);
}

TEST(SimFaults, ImpulseChangesComVelocityByImpulseOverMass) {
  // In free fall without gravity nothing else acts on the centre of mass.
  SimConfig config;
  config.gravity_mps2 = 0.0;
  config.start.drop_height_m = 1.0;
  config.faults.impulses.push_back({0.1, {9.0, -18.0, 4.5}});
  VirtualRobot robot(config, 1);
  for (int k = 0; k < 10; ++k) robot.step_control_period();
  const Vec3 start = robot.com();
  for (int k = 0; k < 50; ++k) robot.step_control_period();  // 0.5 s after the push
  const Vec3 moved = robot.com() - start;
  EXPECT_NEAR(moved.x, 0.5 * 9.0 / 18.0, 1e-9);
  EXPECT_NEAR(moved.y, 0.5 * -18.0 / 18.0, 1e-9);
  EXPECT_NEAR(moved.z, 0.5 * 4.5 / 18.0, 1e-9);
}

TEST(SimFaults, ImpulsePushesARestingRobot) {
  SimConfig config;
  config.faults.impulses.push_back({30.0, {60.0, 0.0, 0.0}});
  VirtualRobot robot(config, 1);
  ASSERT_TRUE(robot.settle(29.0));
  while (robot.time_s() < 30.0 - 1e-9) robot.step_control_period();
  const Vec3 before = robot.com();
  robot.step_physics();
  // Right after the push the centre of mass moves at about 60 / 18 m/s; the ground then brakes it.
  Vec3 v{};
  for (int n = 0; n < topo::kNodes; ++n) v += (1.0 / topo::kNodes) * robot.node_velocity(n);
  EXPECT_NEAR(v.x, 60.0 / 18.0, 0.5);
  for (int k = 0; k < 300; ++k) robot.step_control_period();
  EXPECT_GT(robot.com().x - before.x, 0.2);
}

}  // namespace
}  // namespace sb::sim
