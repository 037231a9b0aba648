#pragma once
// Positions and velocities of the 12 endcap nodes, the interface between the rigid-body world and
// everything that acts on or reads the nodes (cables, sensing, pose).
#include <array>

#include "firmware/topology/geometry.hpp"
#include "sim_hal/vec3.hpp"

namespace sb::sim {

struct NodeStates {
  std::array<Vec3, topo::kNodes> position_m{};
  std::array<Vec3, topo::kNodes> velocity_mps{};
};

using NodeForces = std::array<Vec3, topo::kNodes>;

// A rod as a rigid body, for sensors that ride on it (the virtual IMUs). The rod frame is the
// rigid body's own: z along the rod towards node 2r+1; x and y the body axes (rod axis + 1) % 3
// and (rod axis + 2) % 3 when the robot is in its nominal pose.
struct RodMotion {
  Mat3 world_from_rod{};
  Vec3 centre_velocity_mps{};
  Vec3 angular_velocity_radps{};  // in the world frame
};
using RodMotions = std::array<RodMotion, topo::kRods>;

}  // namespace sb::sim
