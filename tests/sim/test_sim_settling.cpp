// Dropped with each of the 20 faces down, the robot comes to rest on exactly that face: its three
// endcaps in contact, face_down() naming it, and the cables near their 50 N pretension.
#include <gtest/gtest.h>

#include <cmath>

#include "firmware/topology/faces.hpp"
#include "sim_hal/physics/pose.hpp"
#include "sim_hal/virtual_robot.hpp"

namespace sb::sim {
namespace {

constexpr double kMaxSettle_s = 30.0;

class SimSettling : public ::testing::TestWithParam<int> {};

TEST_P(SimSettling, RestsOnThatFaceWithItsThreeContacts) {
  const int face = GetParam();
  SimConfig config;
  config.start.face_down = face;
  config.start.yaw_rad = 0.3 * face;  // some variety in heading; physics does not care
  VirtualRobot robot(config, 7);
  EXPECT_EQ(robot.face_down(), face) << "at release";

  ASSERT_TRUE(robot.settle(kMaxSettle_s)) << "still moving after " << kMaxSettle_s << " s";
  EXPECT_EQ(robot.contact_bits(), topo::face_node_mask(face));
  EXPECT_EQ(robot.face_down(), face);
  for (int n = 0; n < topo::kNodes; ++n) {
    EXPECT_TRUE(robot.contact_reading(n).valid);
    if (topo::kFaceList[face].has(n)) {
      EXPECT_NEAR(robot.node_position(n).z, config.rod.radius_m, 0.002) << "endcap " << n;
    }
  }

  double sum_N = 0.0;
  for (int c = 0; c < topo::kCables; ++c) sum_N += robot.cable(c).tension_N;
  const double mean_N = sum_N / topo::kCables;
  EXPECT_NEAR(mean_N, config.cable.pretension_N, 0.2 * config.cable.pretension_N);

  // The three contact forces carry the weight.
  double ground_N = 0.0;
  for (int n = 0; n < topo::kNodes; ++n) ground_N += robot.contact_force_N(n);
  EXPECT_NEAR(ground_N, config.total_mass_kg() * config.gravity_mps2, 1.0);
}

INSTANTIATE_TEST_SUITE_P(Sim, SimSettling, ::testing::Range(0, topo::kFaces));

TEST(SimPose, WorldFromBodyRecoversThePlacementRotation) {
  SimConfig config;
  for (int face : {0, 5, 13}) {
    config.start.face_down = face;
    config.start.yaw_rad = 1.0;
    VirtualRobot robot(config, 1);
    const Mat3 expected = face_down_rotation(face, 1.0);
    const Mat3 fitted = robot.world_from_body();
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(fitted[r][c], expected[r][c], 1e-9);
    }
  }
}

TEST(SimPose, WorldFromBodyIsARotationForADeformedRobot) {
  SimConfig config;
  config.start.face_down = 2;
  VirtualRobot robot(config, 1);
  for (int c = 0; c < 6; ++c) robot.command_rest_length(c, 0.7);
  for (int k = 0; k < 200; ++k) robot.step_control_period();
  const Mat3 r = robot.world_from_body();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      double dot_ij = 0.0;
      for (int k = 0; k < 3; ++k) dot_ij += r[k][i] * r[k][j];
      EXPECT_NEAR(dot_ij, i == j ? 1.0 : 0.0, 1e-12);
    }
  }
  const double det = r[0][0] * (r[1][1] * r[2][2] - r[1][2] * r[2][1]) -
                     r[0][1] * (r[1][0] * r[2][2] - r[1][2] * r[2][0]) +
                     r[0][2] * (r[1][0] * r[2][1] - r[1][1] * r[2][0]);
  EXPECT_NEAR(det, 1.0, 1e-12);
}

}  // namespace
}  // namespace sb::sim
