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

}  // namespace sb::sim
