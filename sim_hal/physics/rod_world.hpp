#pragma once
// The rigid-body world: six capsule rods on the ground, stepped by Bullet at a fixed step.
//
// Each rod is a capsule whose two hemisphere centres are exactly its endcap nodes, so a cable
// anchored at a node pulls on the centre of an endcap sphere. Rods collide with the ground and,
// unless contact.rod_rod is off, with each other, with the same friction and restitution: the
// cables alone do not keep them apart (rods used to pass through each other in 1-5 % of samples).
#include <array>
#include <memory>

#include <btBulletDynamicsCommon.h>

#include "sim_hal/config/sim_config.hpp"
#include "sim_hal/physics/ground.hpp"
#include "sim_hal/physics/lean_dynamics_world.hpp"
#include "sim_hal/physics/node_state.hpp"
#include "sim_hal/terrain/terrain.hpp"

namespace sb::sim {

class RodWorld {
 public:
  RodWorld(const SimConfig& config, const Terrain& terrain);
  ~RodWorld();
  RodWorld(const RodWorld&) = delete;
  RodWorld& operator=(const RodWorld&) = delete;

  // Puts the robot at rest in pose world = rotation·nominal + translation, where nominal is the
  // firmware/topology geometry scaled to metres. Forgets all contacts.
  void set_pose(const Mat3& rotation, Vec3 translation_m);

  void read_nodes(NodeStates& out) const;
  void read_rod_motion(RodMotions& out) const;
  // Forces at the endcap nodes for the next step (cleared by the step).
  void apply_node_forces(const NodeForces& forces);
  // Changes every rod's velocity by the same amount: a push on the whole robot.
  void add_velocity(Vec3 delta_mps);
  void step();

  // Calls visit(node, normal_force_N, distance_from_node_m) for each rod–ground contact point of
  // the last step; the endcap is the end of the rod nearer to the point, and the distance is from
  // that endcap's centre to the point (a rod radius on the endcap sphere, more on the shaft).
  template <class Visit>
  void for_each_ground_contact(Visit&& visit) const;

  Vec3 centre_of_mass_m() const;

  // Height of the first ground surface a vertical ray meets at (x, y), as Bullet sees it.
  double ray_ground_height_m(double x_m, double y_m) const;

 private:
  double dt_s_;
  double half_length_m_;
  std::unique_ptr<btDefaultCollisionConfiguration> collision_config_;
  std::unique_ptr<btCollisionDispatcher> dispatcher_;
  std::unique_ptr<btBroadphaseInterface> broadphase_;
  std::unique_ptr<btSequentialImpulseConstraintSolver> solver_;
  std::unique_ptr<LeanDynamicsWorld> world_;
  std::unique_ptr<btCapsuleShapeZ> rod_shape_;
  std::array<std::unique_ptr<btRigidBody>, topo::kRods> rods_;
  std::unique_ptr<Ground> ground_;
};

template <class Visit>
void RodWorld::for_each_ground_contact(Visit&& visit) const {
  const int manifolds = dispatcher_->getNumManifolds();
  for (int m = 0; m < manifolds; ++m) {
    const btPersistentManifold* manifold = dispatcher_->getManifoldByIndexInternal(m);
    const int rod0 = manifold->getBody0()->getUserIndex();
    const int rod1 = manifold->getBody1()->getUserIndex();
    const bool rod_is_a = rod0 >= 0;
    const int rod = rod_is_a ? rod0 : rod1;
    if (rod < 0 || (rod0 >= 0 && rod1 >= 0)) continue;
    for (int p = 0; p < manifold->getNumContacts(); ++p) {
      const btManifoldPoint& point = manifold->getContactPoint(p);
      const btVector3& local = rod_is_a ? point.m_localPointA : point.m_localPointB;
      const double along_m = local.z();
      const btVector3 from_node(
          local.x(), local.y(),
          along_m >= 0.0 ? along_m - half_length_m_ : along_m + half_length_m_);
      visit(2 * rod + (along_m >= 0.0 ? 1 : 0), point.getAppliedImpulse() / dt_s_,
            static_cast<double>(from_node.length()));
    }
  }
}

}  // namespace sb::sim
