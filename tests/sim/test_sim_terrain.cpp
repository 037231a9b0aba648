// Terrain: the idle robot holds on a 20 % incline with friction 1, and the seeded hills have
// exactly the configured steepest grade, in the very surface Bullet collides with.
#include <gtest/gtest.h>

#include <array>
#include <cmath>

#include "firmware/topology/geometry.hpp"
#include "sim_hal/physics/rod_world.hpp"
#include "sim_hal/terrain/terrain.hpp"
#include "sim_hal/util/rng.hpp"
#include "sim_hal/virtual_robot.hpp"

namespace sb::sim {
namespace {

SimConfig incline_config(int face) {
  SimConfig config;
  config.terrain.kind = TerrainKind::kIncline;
  config.terrain.grade = 0.2;
  config.terrain.incline_direction_rad = 0.4;
  config.contact.friction = 1.0;
  config.start.face_down = face;
  return config;
}

class SimInclineHolds : public ::testing::TestWithParam<int> {};

TEST_P(SimInclineHolds, IdleRobotDoesNotSlideAway) {
  VirtualRobot robot(incline_config(GetParam()), 1);
  ASSERT_TRUE(robot.settle(40.0));
  const Vec3 before = robot.com();
  const int face = robot.face_down();
  for (int k = 0; k < 1000; ++k) robot.step_control_period();  // 10 s
  EXPECT_LT(norm(robot.com() - before), 0.03);
  EXPECT_EQ(robot.face_down(), face);
  // It rests on the slope, not on a flat patch: three endcaps on the plane.
  int on_ground = 0;
  for (int n = 0; n < topo::kNodes; ++n) {
    const Vec3 p = robot.node_position(n);
    const double gap_m = (p.z - robot.terrain_height(p.x, p.y)) * robot.terrain_normal(p.x, p.y).z;
    on_ground += gap_m < robot.config().rod.radius_m + 0.002 ? 1 : 0;
  }
  EXPECT_EQ(on_ground, 3);
}

// Open (1, 4, 12) and closed (2, 7, 13) faces. Some open faces facing downhill with their cable
// edge tip over on landing (that edge's tip angle is 16 degrees, the slope 11.3) and roll away.
INSTANTIATE_TEST_SUITE_P(Sim, SimInclineHolds, ::testing::Values(1, 2, 4, 7, 12, 13));

TEST(SimIncline, HeightAndNormalFollowTheGrade) {
  TerrainConfig config;
  config.kind = TerrainKind::kIncline;
  config.grade = 0.2;
  config.incline_direction_rad = 0.5;
  const Terrain t(config);
  const double c = std::cos(0.5);
  const double s = std::sin(0.5);
  EXPECT_NEAR(t.height_m(10.0 * c, 10.0 * s), 2.0, 1e-12);
  EXPECT_NEAR(t.height_m(-s, c), 0.0, 1e-12);  // across the slope it is level
  const Vec3 n = t.normal(3.0, 4.0);
  EXPECT_NEAR(norm(n), 1.0, 1e-12);
  EXPECT_NEAR(std::hypot(n.x, n.y) / n.z, 0.2, 1e-12);
  EXPECT_DOUBLE_EQ(t.steepest_grade(), 0.2);
}

TerrainConfig hills_config(std::uint64_t seed, double max_grade) {
  TerrainConfig config;
  config.kind = TerrainKind::kHills;
  config.hills.seed = seed;
  config.hills.max_grade = max_grade;
  config.hills.extent_m = 40.0;
  return config;
}

// Three points (fractions of a cell) inside the cell's lower-left and upper-right triangles of
// the split along the (1, 0)-(0, 1) diagonal, forming right angles with legs of 0.2 cells.
using CellPoints = std::array<std::array<double, 2>, 3>;
constexpr CellPoints kLowerTriangle{{{0.2, 0.2}, {0.4, 0.2}, {0.2, 0.4}}};
constexpr CellPoints kUpperTriangle{{{0.6, 0.6}, {0.8, 0.6}, {0.6, 0.8}}};

TEST(SimHills, SteepestGradeIsTheConfiguredOne) {
  for (double grade : {0.1, 0.2, 0.33}) {
    for (std::uint64_t seed : {1u, 2u, 3u}) {
      const Terrain t(hills_config(seed, grade));
      EXPECT_NEAR(t.steepest_grade(), grade, 0.01 * grade) << "seed " << seed;
      // Measured on the surface itself: the plane through three points well inside each
      // triangle of each grid cell, whichever way the cell is split.
      const double g = t.grid_m();
      const double e = t.half_extent_m();
      double steepest = 0.0;
      for (double y = -e; y < e - 1e-9; y += g) {
        for (double x = -e; x < e - 1e-9; x += g) {
          for (const CellPoints& p : {kLowerTriangle, kUpperTriangle}) {
            const double z0 = t.height_m(x + g * p[0][0], y + g * p[0][1]);
            const double z1 = t.height_m(x + g * p[1][0], y + g * p[1][1]);
            const double z2 = t.height_m(x + g * p[2][0], y + g * p[2][1]);
            // p1 - p0 = (d, 0) and p2 - p0 = (0, d) by construction.
            const double d = g * (p[1][0] - p[0][0]);
            steepest = std::max(steepest, std::hypot(z1 - z0, z2 - z0) / d);
          }
        }
      }
      EXPECT_NEAR(steepest, grade, 0.01 * grade) << "seed " << seed;
    }
  }
}

TEST(SimHills, SeedDecidesTheField) {
  const Terrain a(hills_config(1, 0.3));
  const Terrain b(hills_config(1, 0.3));
  const Terrain c(hills_config(2, 0.3));
  EXPECT_EQ(a.heights(), b.heights());
  EXPECT_NE(a.heights(), c.heights());
}

TEST(SimHills, BorderMeetsTheFlatGroundAround) {
  const Terrain t(hills_config(4, 0.3));
  const double e = t.half_extent_m();
  for (double u = -e; u <= e; u += 0.1) {
    EXPECT_EQ(t.height_m(u, -e), 0.0);
    EXPECT_EQ(t.height_m(u, e), 0.0);
    EXPECT_EQ(t.height_m(-e, u), 0.0);
    EXPECT_EQ(t.height_m(e, u), 0.0);
  }
  EXPECT_EQ(t.height_m(e + 5.0, 0.0), 0.0);
  EXPECT_GT(t.max_height_m(), 0.1);
}

TEST(SimHills, BulletCollidesWithTheSameSurface) {
  SimConfig config;
  config.terrain = hills_config(5, 0.33);
  const Terrain terrain(config.terrain);
  const RodWorld world(config, terrain);
  Rng rng(17, RngStream::kHills);
  const double e = terrain.half_extent_m() + 2.0;  // also a strip of the flat ground around
  for (int k = 0; k < 5000; ++k) {
    const double x = rng.uniform(-e, e);
    const double y = rng.uniform(-e, e);
    ASSERT_NEAR(world.ray_ground_height_m(x, y), terrain.height_m(x, y), 1e-4)
        << "at " << x << ", " << y;
  }
}

TEST(SimHills, RobotSettlesOnTheHills) {
  SimConfig config;
  config.terrain = hills_config(3, 0.33);
  config.start.x_m = 3.0;
  VirtualRobot robot(config, 1);
  ASSERT_TRUE(robot.settle(40.0));
  int on_ground = 0;
  for (int n = 0; n < topo::kNodes; ++n) on_ground += robot.contact_force_N(n) > 5.0 ? 1 : 0;
  EXPECT_GE(on_ground, 3);
  const Vec3 c = robot.com();
  EXPECT_GT(c.z - robot.terrain_height(c.x, c.y), 0.4);
}

}  // namespace
}  // namespace sb::sim
