#include "sim_hal/physics/ground.hpp"

#include <BulletCollision/CollisionShapes/btHeightfieldTerrainShape.h>

namespace sb::sim {
namespace {

void add(Ground& ground, std::unique_ptr<btCollisionShape> shape, const btVector3& origin,
         const ContactConfig& contact) {
  btRigidBody::btRigidBodyConstructionInfo ci(0.0, nullptr, shape.get());
  ci.m_startWorldTransform.setIdentity();
  ci.m_startWorldTransform.setOrigin(origin);
  ci.m_friction = contact_coefficient_root(contact.friction);
  ci.m_restitution = contact_coefficient_root(contact.restitution);
  ground.bodies.push_back(std::make_unique<btRigidBody>(ci));
  ground.shapes.push_back(std::move(shape));
}

void add_hills(Ground& ground, const Terrain& terrain, const ContactConfig& contact) {
  ground.heightfield = terrain.heights();
  const int n = terrain.samples_per_side();
  const double top_m = terrain.max_height_m();
  auto field = std::make_unique<btHeightfieldTerrainShape>(n, n, ground.heightfield.data(), 0.0,
                                                           top_m, 2, false);
  field->setLocalScaling({terrain.grid_m(), terrain.grid_m(), 1.0});
  // Bullet centres a heightfield on its bounding box.
  add(ground, std::move(field), {0.0, 0.0, 0.5 * top_m}, contact);

  const double e = terrain.half_extent_m();
  const double far_m = 1000.0;
  const double depth_m = 5.0;
  for (int side = 0; side < 4; ++side) {
    const double s = (side % 2 == 0) ? 1.0 : -1.0;
    const bool beyond_x = side < 2;
    const btVector3 half = beyond_x ? btVector3(far_m / 2, e + far_m, depth_m / 2)
                                    : btVector3(e, far_m / 2, depth_m / 2);
    const btVector3 centre = beyond_x ? btVector3(s * (e + far_m / 2), 0.0, -depth_m / 2)
                                      : btVector3(0.0, s * (e + far_m / 2), -depth_m / 2);
    add(ground, std::make_unique<btBoxShape>(half), centre, contact);
  }
}

}  // namespace

std::unique_ptr<Ground> build_ground(const Terrain& terrain, const ContactConfig& contact) {
  auto ground = std::make_unique<Ground>();
  switch (terrain.kind()) {
    case TerrainKind::kFlat:
    case TerrainKind::kIncline: {
      const Vec3 n = terrain.normal(0.0, 0.0);  // both planes pass through the origin
      add(*ground, std::make_unique<btStaticPlaneShape>(btVector3(n.x, n.y, n.z), 0.0),
          {0.0, 0.0, 0.0}, contact);
      break;
    }
    case TerrainKind::kHills:
      add_hills(*ground, terrain, contact);
      break;
  }
  return ground;
}

}  // namespace sb::sim
