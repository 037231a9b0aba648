// Rod-rod contact: two rods driven into each other do not pass through with it on, and do with
// it off (so the measurement can fail); the clearance geometry; the per-run statistics.
#include <gtest/gtest.h>

#include <cmath>

#include "firmware/topology/geometry.hpp"
#include "sim_hal/physics/rod_clearance.hpp"
#include "sim_hal/physics/rod_world.hpp"
#include "sim_hal/terrain/terrain.hpp"
#include "sim_hal/virtual_robot.hpp"

namespace sb::sim {
namespace {

TEST(SimRodClearance, SegmentDistanceOfCrossingParallelAndEndToEndSegments) {
  // Crossing at right angles, 0.3 apart.
  EXPECT_NEAR(segment_distance_m({-1, 0, 0}, {1, 0, 0}, {0, -1, 0.3}, {0, 1, 0.3}), 0.3, 1e-15);
  // Parallel and overlapping.
  EXPECT_NEAR(segment_distance_m({0, 0, 0}, {1, 0, 0}, {0.5, 0.2, 0}, {2, 0.2, 0}), 0.2, 1e-15);
  // Collinear, end to end with a gap.
  EXPECT_NEAR(segment_distance_m({0, 0, 0}, {1, 0, 0}, {1.5, 0, 0}, {3, 0, 0}), 0.5, 1e-15);
  // Closest points at an end of one and inside the other.
  EXPECT_NEAR(segment_distance_m({0, 0, 0}, {1, 0, 0}, {2, -1, 0}, {2, 1, 0}), 1.0, 1e-15);
}

TEST(SimRodClearance, NominalIcosahedronKeepsPerpendicularRodsAQuarterLengthApart) {
  const SimConfig config;
  NodeStates nodes;
  for (int n = 0; n < topo::kNodes; ++n) {
    const topo::IVec3 q = topo::kNodePositionsQ[n];
    nodes.position_m[n] = (config.rod.length_m / 4) * Vec3{1.0 * q.x, 1.0 * q.y, 1.0 * q.z};
  }
  EXPECT_NEAR(min_rod_clearance_m(nodes, config.rod.radius_m),
              config.rod.length_m / 4 - 2 * config.rod.radius_m, 1e-12);
}

// Rod 0 (along x, offset in z) is pushed across rods 2 and 3 (along y, at z = 0), weightless and
// without cables; returns the smallest clearance seen over 0.3 s.
double drive_rod_0_across_rods_2_and_3(bool rod_rod) {
  SimConfig config;
  config.gravity_mps2 = 0.0;
  config.contact.rod_rod = rod_rod;
  const Terrain terrain(config.terrain);
  RodWorld world(config, terrain);
  Mat3 identity{};
  for (int k = 0; k < 3; ++k) identity[k][k] = 1.0;
  world.set_pose(identity, {0.0, 0.0, 3.0});  // far above the ground
  NodeStates nodes;
  double closest_m = 1e9;
  for (int step = 0; step < 300; ++step) {
    world.read_nodes(nodes);
    closest_m = std::min(closest_m, min_rod_clearance_m(nodes, config.rod.radius_m));
    const double toward_m = 3.0 - 0.5 * (nodes.position_m[0].z + nodes.position_m[1].z);
    NodeForces forces{};
    forces[0] = {0.0, 0.0, std::copysign(100.0, toward_m)};
    forces[1] = forces[0];
    world.apply_node_forces(forces);
    world.step();
  }
  return closest_m;
}

TEST(SimRodContact, RodsDrivenIntoEachOtherDoNotPassThrough) {
  const double closest_m = drive_rod_0_across_rods_2_and_3(true);
  EXPECT_GT(closest_m, -0.005);
  EXPECT_LT(closest_m, 0.002);  // they did meet
}

TEST(SimRodContact, WithoutRodContactTheSameRodsPassThrough) {
  EXPECT_LT(drive_rod_0_across_rods_2_and_3(false), -0.05);
}

TEST(SimRodContact, StatsOfARestingRobotShowNoContact) {
  SimConfig config;
  config.start.face_down = 4;
  VirtualRobot robot(config, 1);
  ASSERT_TRUE(robot.settle(30.0));
  const RodContactStats stats = robot.rod_contact_stats();
  EXPECT_EQ(stats.contacts, 0u);
  EXPECT_GT(stats.min_clearance_m, 0.2);
  EXPECT_LT(stats.min_clearance_m, config.rod.length_m / 4 - 2 * config.rod.radius_m + 1e-3);
}

TEST(SimRodContact, StatsCountStepsInContact) {
  RodClearanceMonitor monitor(0.031);
  NodeStates nodes;
  for (int rod = 0; rod < topo::kRods; ++rod) {
    nodes.position_m[2 * rod] = {-1.0, 0.0, 1.0 * rod};
    nodes.position_m[2 * rod + 1] = {1.0, 0.0, 1.0 * rod};
  }
  monitor.sample(nodes);
  EXPECT_EQ(monitor.stats().contacts, 0u);
  EXPECT_NEAR(monitor.stats().min_clearance_m, 1.0 - 0.062, 1e-12);
  nodes.position_m[2] = {-1.0, 0.0, 0.05};  // rod 1 now crosses within 0.062 of rod 0
  nodes.position_m[3] = {1.0, 0.0, 0.05};
  monitor.sample(nodes);
  monitor.sample(nodes);
  EXPECT_EQ(monitor.stats().contacts, 2u);
  EXPECT_NEAR(monitor.stats().min_clearance_m, 0.05 - 0.062, 1e-12);
}

TEST(SimRodInertia, UniformRodIsTheSolidCylinder) {
  RodConfig rod;
  const double m = rod.mass_kg, r = rod.radius_m, l = rod.length_m;
  EXPECT_DOUBLE_EQ(rod.inertia_across_kgm2(), m * (3 * r * r + l * l) / 12);
}

TEST(SimRodInertia, EndcapShareMovesMassToTheEnds) {
  RodConfig rod;
  rod.endcap_mass_share = 0.5;
  const double m = rod.mass_kg, r = rod.radius_m, l = rod.length_m;
  // 1.5 kg cylinder + two 0.75 kg points at ±0.75 m.
  const double expected = 0.5 * m * (3 * r * r + l * l) / 12 + 2 * 0.25 * m * (l / 2) * (l / 2);
  EXPECT_DOUBLE_EQ(rod.inertia_across_kgm2(), expected);
  EXPECT_NEAR(rod.inertia_across_kgm2(), 0.2814 + 0.84375, 0.001);  // 2x the uniform 0.563
}

TEST(SimRodInertia, CriticalDampingFollowsTheEndcapMass) {
  SimConfig config;
  EXPECT_NEAR(config.critical_cable_damping_Ns_per_m(), 67.0, 0.2);  // the documented default
  config.rod.endcap_mass_share = 0.5;
  EXPECT_NEAR(config.critical_cable_damping_Ns_per_m(), 85.0, 0.2);
}

// The world uses that inertia: the same torque impulse spins a rod with endcap masses slower by
// the ratio of the inertias.
TEST(SimRodInertia, TheWorldSpinsRodsWithTheConfiguredInertia) {
  auto spin_rate = [](double share) {
    SimConfig config;
    config.gravity_mps2 = 0.0;
    config.rod.endcap_mass_share = share;
    const Terrain terrain(config.terrain);
    RodWorld world(config, terrain);
    Mat3 identity{};
    for (int k = 0; k < 3; ++k) identity[k][k] = 1.0;
    world.set_pose(identity, {0.0, 0.0, 3.0});
    NodeStates nodes;
    world.read_nodes(nodes);
    // Equal and opposite 10 N across rod 0 at its two ends for one step: a pure torque.
    NodeForces forces{};
    forces[0] = {0.0, 0.0, 10.0};
    forces[1] = {0.0, 0.0, -10.0};
    world.apply_node_forces(forces);
    world.step();
    world.read_nodes(nodes);
    // End speed / half length = angular rate.
    return norm(nodes.velocity_mps[1]) / (0.5 * config.rod.length_m);
  };
  RodConfig uniform;
  RodConfig heavy_ends;
  heavy_ends.endcap_mass_share = 0.5;
  EXPECT_NEAR(spin_rate(0.0) / spin_rate(0.5),
              heavy_ends.inertia_across_kgm2() / uniform.inertia_across_kgm2(), 1e-9);
  // And the absolute rate: torque 10 N · 1.5 m for 1 ms over I.
  EXPECT_NEAR(spin_rate(0.0), 10.0 * 1.5 * 0.001 / uniform.inertia_across_kgm2(), 1e-9);
}

}  // namespace
}  // namespace sb::sim
