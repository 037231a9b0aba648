#pragma once
// The static ground bodies for a terrain: a plane for flat ground and inclines; for hills a
// Bullet heightfield over the field plus four flat boxes around it, their tops at the field's
// border height 0, so the ground goes on where the hills end.
#include <cmath>
#include <memory>
#include <vector>

#include <btBulletDynamicsCommon.h>

#include "sim_hal/config/sim_config.hpp"
#include "sim_hal/terrain/terrain.hpp"

namespace sb::sim {

struct Ground {
  std::vector<std::unique_ptr<btCollisionShape>> shapes;
  std::vector<std::unique_ptr<btRigidBody>> bodies;  // static, not yet in any world
  std::vector<double> heightfield;                   // samples Bullet reads in place
};

// Bullet combines two bodies' friction and restitution by multiplying them; every body (rods and
// ground) carries the square root of the configured coefficient so every pair gets exactly it.
inline double contact_coefficient_root(double coefficient) {
  return std::sqrt(coefficient);
}

std::unique_ptr<Ground> build_ground(const Terrain& terrain, const ContactConfig& contact);

}  // namespace sb::sim
