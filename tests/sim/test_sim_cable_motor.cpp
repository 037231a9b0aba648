// The cable law (tension only, spring plus damper that never pushes) and the motor model (speed
// limit, commandable range, stall), alone and inside the virtual robot.
#include <gtest/gtest.h>

#include <cmath>

#include "firmware/topology/edges.hpp"
#include "sim_hal/physics/cable_law.hpp"
#include "sim_hal/physics/cable_network.hpp"
#include "sim_hal/physics/pose.hpp"
#include "sim_hal/virtual_robot.hpp"

namespace sb::sim {
namespace {

constexpr double kK = 3000.0;
constexpr double kC = 67.0;

TEST(SimCableLaw, SlackCableCarriesNothing) {
  EXPECT_EQ(cable_tension_N(0.90, 0.90, 0.0, kK, kC), 0.0);
  EXPECT_EQ(cable_tension_N(0.80, 0.90, 0.0, kK, kC), 0.0);
  // Even when it is being stretched fast: slack is slack.
  EXPECT_EQ(cable_tension_N(0.89, 0.90, 5.0, kK, kC), 0.0);
}

TEST(SimCableLaw, TautCableIsALinearSpring) {
  EXPECT_NEAR(cable_tension_N(0.91, 0.90, 0.0, kK, kC), kK * 0.01, 1e-9);
  EXPECT_NEAR(cable_tension_N(1.00, 0.90, 0.0, kK, kC), kK * 0.10, 1e-9);
}

TEST(SimCableLaw, DamperAddsWhenExtendingAndSubtractsWhenContracting) {
  const double still = cable_tension_N(0.92, 0.90, 0.0, kK, kC);
  EXPECT_DOUBLE_EQ(cable_tension_N(0.92, 0.90, 0.1, kK, kC), still + kC * 0.1);
  EXPECT_DOUBLE_EQ(cable_tension_N(0.92, 0.90, -0.1, kK, kC), still - kC * 0.1);
}

TEST(SimCableLaw, DamperNeverMakesTheCablePush) {
  EXPECT_EQ(cable_tension_N(0.901, 0.90, -10.0, kK, kC), 0.0);
}

TEST(SimCableNetwork, NominalShapeIsPrestressedAndInSelfEquilibrium) {
  const SimConfig config;
  CableNetwork cables(config);
  NodeStates nodes;
  nodes.position_m = nominal_nodes_m(config.rod.length_m);
  NodeForces forces{};
  cables.compute_forces(nodes, forces);
  for (int c = 0; c < topo::kCables; ++c) {
    EXPECT_NEAR(cables.muscle(c).tension_N, config.cable.pretension_N, 1e-9) << "cable " << c;
  }
  // The cables' pull on each endcap points straight along its rod, into the rod: the rod's
  // compression balances it, so the unloaded icosahedron is an equilibrium.
  for (int n = 0; n < topo::kNodes; ++n) {
    const Vec3 outward = nodes.position_m[n] - nodes.position_m[topo::other_end(n)];
    const Vec3 f = forces[n];
    EXPECT_NEAR(norm(cross(f, outward)), 0.0, 1e-9) << "node " << n;
    EXPECT_LT(dot(f, outward), 0.0) << "node " << n;
  }
  Vec3 total{};
  for (const Vec3& f : forces) total += f;
  EXPECT_NEAR(norm(total), 0.0, 1e-9);
}

TEST(SimCableNetwork, BrokenCableExertsNoForce) {
  const SimConfig config;
  CableNetwork cables(config);
  NodeStates nodes;
  nodes.position_m = nominal_nodes_m(config.rod.length_m);
  NodeForces intact{};
  cables.compute_forces(nodes, intact);
  cables.break_cable(5);
  NodeForces broken{};
  cables.compute_forces(nodes, broken);
  EXPECT_EQ(cables.muscle(5).tension_N, 0.0);
  const topo::Edge e = topo::kCableEdges[5];
  const Vec3 pull = (config.cable.pretension_N / cables.muscle(5).length_m) *
                    (nodes.position_m[e.b] - nodes.position_m[e.a]);
  EXPECT_NEAR(norm(intact[e.a] - broken[e.a] - pull), 0.0, 1e-9);
  EXPECT_NEAR(norm(intact[e.b] - broken[e.b] + pull), 0.0, 1e-9);
}

MotorLimits limits() {
  MotorLimits l;
  l.speed_mps = 0.2;
  l.min_rest_length_m = 0.6;
  l.max_rest_length_m = 1.1;
  l.stall_tension_N = 300.0;
  return l;
}

// Winch: 300 N stall, 0.25 m/s no-load, drive limit 0.3 m/s so the curve is what limits.
MotorLimits winch() {
  MotorLimits l = limits();
  l.model = MotorModel::kWinch;
  l.speed_mps = 0.3;
  l.no_load_speed_mps = 0.25;
  l.holding_tension_N = 300.0;
  return l;
}

// Rest-length speed (+ pays out) over `steps` steps of 1 ms at constant tension.
double winch_speed_mps(const MotorLimits& l, double tension_N, double target_m, int steps = 100) {
  Motor m{0.9, 0.9};
  m.command(target_m, l);
  for (int k = 0; k < steps; ++k) m.step(tension_N, 0.001, l);
  return (m.rest_length_m - 0.9) / (steps * 0.001);
}

TEST(SimWinch, ReelsInAtTheNoLoadSpeedWithoutTension) {
  EXPECT_NEAR(winch_speed_mps(winch(), 0.0, 0.6), -0.25, 1e-9);
}

TEST(SimWinch, SpeedFallsLinearlyWithTension) {
  EXPECT_NEAR(winch_speed_mps(winch(), 150.0, 0.6), -0.125, 1e-9);
  EXPECT_NEAR(winch_speed_mps(winch(), 240.0, 0.6), -0.05, 1e-9);
}

TEST(SimWinch, TheDriveLimitCapsTheCurve) {
  MotorLimits l = winch();
  l.speed_mps = 0.2;
  EXPECT_NEAR(winch_speed_mps(l, 0.0, 0.6), -0.2, 1e-9);
  EXPECT_NEAR(winch_speed_mps(l, 150.0, 0.6), -0.125, 1e-9);
}

TEST(SimWinch, AtStallItHoldsAndReportsTheStall) {
  Motor m{0.9, 0.9};
  m.command(0.6, winch());
  m.step(300.0, 0.001, winch());
  EXPECT_EQ(m.rest_length_m, 0.9);
  EXPECT_TRUE(m.stalled);
  m.step(299.0, 0.001, winch());
  EXPECT_LT(m.rest_length_m, 0.9);
  EXPECT_FALSE(m.stalled);
}

TEST(SimWinch, AboveHoldingTheCablePaysOutWhateverTheCommand) {
  MotorLimits l = winch();
  l.holding_tension_N = 350.0;
  // Between stall and holding: held, not back-driven.
  EXPECT_NEAR(winch_speed_mps(l, 340.0, 0.6), 0.0, 1e-12);
  EXPECT_NEAR(winch_speed_mps(l, 340.0, 0.9), 0.0, 1e-12);
  // 60 N above holding: 0.25 m/s per 300 N of the curve -> 0.05 m/s out, commanded in or held.
  EXPECT_NEAR(winch_speed_mps(l, 410.0, 0.6), 0.05, 1e-9);
  EXPECT_NEAR(winch_speed_mps(l, 410.0, 0.9), 0.05, 1e-9);
  // Paying out faster on command is still allowed.
  EXPECT_NEAR(winch_speed_mps(l, 410.0, 1.1), 0.3, 1e-9);
  Motor m{0.9, 0.9};
  m.step(410.0, 0.001, l);
  EXPECT_TRUE(m.back_driven);
}

// A drive's power stage off (Motor::unpowered): the gear holds up to holding_tension_N, above it
// the cable pays out at the winch curve's back-drive slope, in either model, whatever the command.
TEST(SimUnpowered, TheGearHoldsUpToTheHoldingTensionThenTheCablePaysOut) {
  for (MotorLimits l : {winch(), limits()}) {
    l.no_load_speed_mps = 0.25;  // the ideal model's limits carry the curve's numbers too
    l.holding_tension_N = 300.0;
    const auto speed = [&](double tension_N, double target_m) {
      Motor m{0.9, 0.9};
      m.unpowered = true;
      m.command(target_m, l);
      for (int k = 0; k < 100; ++k) m.step(tension_N, 0.001, l);
      EXPECT_EQ(m.target_m, m.rest_length_m) << "powered again, it starts where the cable is";
      return (m.rest_length_m - 0.9) / 0.1;
    };
    // At the holding tension and below: held, commanded in, out or not.
    EXPECT_EQ(speed(300.0, 0.6), 0.0);
    EXPECT_EQ(speed(100.0, 1.1), 0.0);
    EXPECT_EQ(speed(0.0, 0.6), 0.0);
    // 60 N above: 0.25 m/s per 300 N -> 0.05 m/s out, whatever the command.
    EXPECT_NEAR(speed(360.0, 0.6), 0.05, 1e-9);
    EXPECT_NEAR(speed(360.0, 1.1), 0.05, 1e-9);
  }
  // Paying out stops at the longest rest length; powered again, commands count.
  MotorLimits l = limits();
  l.no_load_speed_mps = 0.25;
  l.holding_tension_N = 300.0;
  Motor m{1.09, 1.09};
  m.unpowered = true;
  for (int k = 0; k < 1000; ++k) m.step(1000.0, 0.001, l);
  EXPECT_EQ(m.rest_length_m, 1.1);
  EXPECT_TRUE(m.back_driven);
  m.unpowered = false;
  m.command(1.0, l);
  for (int k = 0; k < 100; ++k) m.step(0.0, 0.001, l);
  EXPECT_NEAR(m.rest_length_m, 1.08, 1e-9);  // 0.2 m/s for 0.1 s
}

TEST(SimUnpowered, InTheVirtualRobotAPoweredOffMotorIsPulledOutAboveHolding) {
  SimConfig c;
  c.motor.holding_tension_N = 0.0;  // no gear friction at all: any tension pulls the cable out
  c.motor.stall_tension_N = 300.0;
  VirtualRobot robot(c, 1);
  ASSERT_TRUE(robot.settle(30.0));
  const double held_m = robot.cable(0).rest_length_m;
  ASSERT_GT(robot.cable(0).tension_N, 1.0) << "the cable must be taut for the test to mean much";
  robot.set_motor_powered(0, false);
  for (int i = 0; i < 200; ++i) robot.step_physics();
  EXPECT_GT(robot.cable(0).rest_length_m, held_m + 1e-4);
  const double other_before_m = robot.cable(5).rest_length_m;
  for (int i = 0; i < 10; ++i) robot.step_physics();
  EXPECT_NEAR(robot.cable(5).rest_length_m, other_before_m, 1e-12) << "powered: it holds";
}

TEST(SimWinch, BackDrivingStopsAtTheLongestRestLength) {
  Motor m{1.09, 1.09};
  for (int k = 0; k < 1000; ++k) m.step(1000.0, 0.001, winch());
  EXPECT_EQ(m.rest_length_m, 1.1);
}

TEST(SimWinch, LagReachesTwoThirdsOfTheDemandInOneTimeConstant) {
  MotorLimits l = winch();
  l.lag_time_constant_s = 0.05;
  Motor m{0.9, 0.9};
  m.command(0.6, l);
  for (int k = 0; k < 50; ++k) m.step(0.0, 0.001, l);
  EXPECT_NEAR(m.speed_mps, -0.25 * (1.0 - std::exp(-1.0)), 1e-9);
  for (int k = 0; k < 450; ++k) m.step(0.0, 0.001, l);
  EXPECT_NEAR(m.speed_mps, -0.25, 0.25 * std::exp(-9.0) + 1e-12);
  // Without the lag the first step is already at full speed.
  Motor fast{0.9, 0.9};
  fast.command(0.6, winch());
  fast.step(0.0, 0.001, winch());
  EXPECT_NEAR(fast.speed_mps, -0.25, 1e-12);
}

TEST(SimWinch, StopsOnTargetDespiteTheLag) {
  MotorLimits l = winch();
  l.lag_time_constant_s = 0.05;
  Motor m{0.9, 0.9};
  m.command(0.85, l);
  for (int k = 0; k < 2000; ++k) m.step(0.0, 0.001, l);
  EXPECT_NEAR(m.rest_length_m, 0.85, 1e-12);
}

TEST(SimWinch, IdealIsTheDefaultModel) {
  EXPECT_EQ(SimConfig{}.motor.model, MotorModel::kIdeal);
  EXPECT_EQ(motor_limits(SimConfig{}.motor).model, MotorModel::kIdeal);
}

TEST(SimMotor, MovesAtTheSpeedLimitAndStopsOnTarget) {
  Motor m{0.9, 0.9};
  m.command(0.7, limits());
  for (int k = 0; k < 500; ++k) {
    const double before = m.rest_length_m;
    m.step(50.0, 0.001, limits());
    EXPECT_LE(std::abs(m.rest_length_m - before), 0.2 * 0.001 + 1e-15);
  }
  EXPECT_NEAR(m.rest_length_m, 0.8, 1e-9);  // 0.5 s at 0.2 m/s
  for (int k = 0; k < 1000; ++k) m.step(50.0, 0.001, limits());
  EXPECT_DOUBLE_EQ(m.rest_length_m, 0.7);  // arrives exactly, no overshoot
}

TEST(SimMotor, TargetsAreClampedToTheCommandableRange) {
  Motor m{0.9, 0.9};
  m.command(0.1, limits());
  EXPECT_EQ(m.target_m, 0.6);
  m.command(2.0, limits());
  EXPECT_EQ(m.target_m, 1.1);
  for (int k = 0; k < 3000; ++k) m.step(0.0, 0.001, limits());
  EXPECT_DOUBLE_EQ(m.rest_length_m, 1.1);
}

TEST(SimMotor, StallsAgainstHighTensionButStillPaysOut) {
  Motor m{0.9, 0.9};
  m.command(0.6, limits());
  m.step(300.1, 0.001, limits());
  EXPECT_TRUE(m.stalled);
  EXPECT_EQ(m.rest_length_m, 0.9);
  m.step(299.9, 0.001, limits());  // below stall it shortens again
  EXPECT_FALSE(m.stalled);
  EXPECT_LT(m.rest_length_m, 0.9);
  m.command(1.0, limits());
  const double before = m.rest_length_m;
  m.step(1000.0, 0.001, limits());  // lengthening is always allowed
  EXPECT_FALSE(m.stalled);
  EXPECT_GT(m.rest_length_m, before);
}

TEST(SimMotor, StuckMotorIgnoresCommands) {
  Motor m{0.9, 0.8};
  m.stuck = true;
  m.command(0.6, limits());
  for (int k = 0; k < 100; ++k) m.step(0.0, 0.001, limits());
  EXPECT_EQ(m.rest_length_m, 0.9);
}

TEST(SimRobotMotors, RestLengthsFollowCommandsAtScaledSpeedWithinBounds) {
  SimConfig config;
  config.motor.speed_scale = 0.5;  // 0.1 m/s
  VirtualRobot robot(config, 1);
  ASSERT_TRUE(robot.settle(30.0));
  const double l0 = config.initial_rest_length_m();
  robot.command_rest_length(0, 0.1);  // clamped to 0.6
  robot.command_rest_length(1, 5.0);  // clamped to 1.1
  double previous0 = robot.cable(0).rest_length_m;
  for (int k = 0; k < 1000; ++k) {
    robot.step_physics();
    const double now0 = robot.cable(0).rest_length_m;
    EXPECT_LE(previous0 - now0, 0.1 * config.physics_dt_s + 1e-12);
    previous0 = now0;
  }
  EXPECT_NEAR(robot.cable(0).rest_length_m, l0 - 0.1, 1e-9);  // 1 s at 0.1 m/s
  EXPECT_NEAR(robot.cable(1).rest_length_m, l0 + 0.1, 1e-9);
  for (int k = 0; k < 5000; ++k) robot.step_physics();
  EXPECT_GE(robot.cable(0).rest_length_m, 0.6);
  EXPECT_LE(robot.cable(1).rest_length_m, 1.1);
  EXPECT_DOUBLE_EQ(robot.cable(1).rest_length_m, 1.1);
}

TEST(SimRobotMotors, StallLimitsHowHardTheMotorsCanPull) {
  SimConfig config;
  config.motor.stall_tension_N = 120.0;
  VirtualRobot robot(config, 1);
  ASSERT_TRUE(robot.settle(30.0));
  for (int c = 0; c < topo::kCables; ++c) robot.command_rest_length(c, 0.6);
  bool saw_stall = false;
  for (int k = 0; k < 300; ++k) {
    robot.step_control_period();
    for (int c = 0; c < topo::kCables; ++c) {
      const CableState s = robot.cable(c);
      if (s.stalled) {
        saw_stall = true;
        // The motor decided on the tension of one step earlier.
        EXPECT_GT(s.tension_N, config.motor.stall_tension_N - 1.0);
      }
    }
  }
  EXPECT_TRUE(saw_stall);
  // Everything shortened as far as the stall allowed, not to the commanded 0.6 m.
  for (int c = 0; c < topo::kCables; ++c) EXPECT_GT(robot.cable(c).rest_length_m, 0.6) << c;
  // Paying out is allowed even while stalled.
  for (int c = 0; c < topo::kCables; ++c) robot.command_rest_length(c, 1.0);
  const double before = robot.cable(0).rest_length_m;
  robot.step_control_period();
  EXPECT_GT(robot.cable(0).rest_length_m, before);
  EXPECT_FALSE(robot.cable(0).stalled);
}

}  // namespace
}  // namespace sb::sim
