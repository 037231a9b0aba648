#include "sim_hal/physics/rod_world.hpp"

#include "firmware/topology/geometry.hpp"

namespace sb::sim {
namespace {

// Collision groups: rods see the ground, and each other when rod-rod contact is on.
constexpr int kGroundGroup = 1 << 0;
constexpr int kRodGroup = 1 << 1;

// Rod-ground pairs (6 on flat ground; more on hills, whose boxes or heightfield cells each pair
// with a rod) plus at most 15 rod-rod pairs, with room to spare.
constexpr int kManifoldPoolSize = 96;

btVector3 bt(Vec3 v) {
  return {v.x, v.y, v.z};
}
Vec3 vec(const btVector3& v) {
  return {v.x(), v.y(), v.z()};
}

// A proper rotation taking the rod's local z (its axis, node 2r at -L/2, node 2r+1 at +L/2) onto
// the rod's nominal axis: the columns are a cyclic permutation of the unit axes.
btMatrix3x3 nominal_rod_basis(int rod) {
  const int axis = topo::rod_axis(rod);
  btMatrix3x3 m;
  m.setValue(0, 0, 0, 0, 0, 0, 0, 0, 0);
  m[(axis + 1) % 3][0] = 1.0;
  m[(axis + 2) % 3][1] = 1.0;
  m[axis][2] = 1.0;
  return m;
}

btMatrix3x3 to_bt(const Mat3& r) {
  return {r[0][0], r[0][1], r[0][2], r[1][0], r[1][1], r[1][2], r[2][0], r[2][1], r[2][2]};
}

}  // namespace

RodWorld::RodWorld(const SimConfig& config, const Terrain& terrain)
    : dt_s_(config.physics_dt_s), half_length_m_(0.5 * config.rod.length_m) {
  // Six rods on the ground need a handful of manifolds and algorithms. Bullet's default pools hold
  // 4096 of each and are zeroed up front: ~7 MB and ~20 ms per robot, a third of a 10 s training
  // episode's physics. Past the pool Bullet falls back to the heap, so nothing else changes.
  btDefaultCollisionConstructionInfo pools;
  pools.m_defaultMaxPersistentManifoldPoolSize = kManifoldPoolSize;
  pools.m_defaultMaxCollisionAlgorithmPoolSize = kManifoldPoolSize;
  collision_config_ = std::make_unique<btDefaultCollisionConfiguration>(pools);
  dispatcher_ = std::make_unique<btCollisionDispatcher>(collision_config_.get());
  broadphase_ = std::make_unique<btDbvtBroadphase>();
  solver_ = std::make_unique<btSequentialImpulseConstraintSolver>();
  world_ = std::make_unique<LeanDynamicsWorld>(dispatcher_.get(), broadphase_.get(), solver_.get(),
                                               collision_config_.get());
  world_->setGravity({0.0, 0.0, -config.gravity_mps2});
  btContactSolverInfo& info = world_->getSolverInfo();
  info.m_numIterations = config.solver_iterations;
  // Two friction directions per contact: with Bullet's default single one an endcap has no
  // friction across its slip direction, and the idle robot crept 3 cm in 10 s on a 20 % incline
  // (1 mm with two).
  info.m_solverMode |= SOLVER_USE_2_FRICTION_DIRECTIONS;

  ground_ = build_ground(terrain, config.contact);
  for (auto& body : ground_->bodies) world_->addRigidBody(body.get(), kGroundGroup, kRodGroup);
  const int rod_mask = config.contact.rod_rod ? (kGroundGroup | kRodGroup) : kGroundGroup;

  const double mass = config.rod.mass_kg;
  const double r = config.rod.radius_m;
  const double len = config.rod.length_m;
  rod_shape_ = std::make_unique<btCapsuleShapeZ>(r, len);
  // A solid cylinder plus the endcap point masses (rod.endcap_mass_share), across the rod.
  const double across = config.rod.inertia_across_kgm2();
  const btVector3 inertia(across, across, 0.5 * mass * r * r);
  // The rod does not spin about its own axis. Cables act on the axis and the capsule is
  // axisymmetric, so the spin angle changes nothing but the contact kinematics, where a free spin
  // (axial inertia 0.0014 kg·m²) lets every endcap roll like a ball caster: the robot rolled away
  // down a 20 % incline with friction 1. In the real robot the cables attach off-axis and hold
  // the spin (order 10 N·m/rad per endcap); the model takes that restraint as rigid.
  const btVector3 inverse_inertia(1.0 / across, 1.0 / across, 0.0);
  for (int rod = 0; rod < topo::kRods; ++rod) {
    btRigidBody::btRigidBodyConstructionInfo ci(mass, nullptr, rod_shape_.get(), inertia);
    // No air drag: the cables' dampers and the ground are the only losses.
    ci.m_linearDamping = 0.0;
    ci.m_angularDamping = 0.0;
    // Bullet multiplies the two bodies' coefficients. Rods and ground each carry the square root
    // of the configured value, so rod-ground and rod-rod pairs both get exactly it (for the
    // defaults 1 and 0 the roots are exact).
    ci.m_friction = contact_coefficient_root(config.contact.friction);
    ci.m_restitution = contact_coefficient_root(config.contact.restitution);
    rods_[rod] = std::make_unique<btRigidBody>(ci);
    rods_[rod]->setInvInertiaDiagLocal(inverse_inertia);
    rods_[rod]->updateInertiaTensor();
    // No gyroscopic term: with no spin the angular velocity stays across the rod, where the
    // inertia is isotropic, so ω × Iω is exactly zero.
    rods_[rod]->setFlags(rods_[rod]->getFlags() & ~BT_ENABLE_GYROSCOPIC_FORCE_IMPLICIT_BODY);
    rods_[rod]->setUserIndex(rod);
    // Sleeping would freeze a robot whose motors are about to move; never deactivate.
    rods_[rod]->setActivationState(DISABLE_DEACTIVATION);
    world_->addRigidBody(rods_[rod].get(), kRodGroup, rod_mask);
  }
  Mat3 identity{};
  for (int k = 0; k < 3; ++k) identity[k][k] = 1.0;
  set_pose(identity, {});
}

RodWorld::~RodWorld() {
  for (auto& rod : rods_) world_->removeRigidBody(rod.get());
  for (auto& body : ground_->bodies) world_->removeRigidBody(body.get());
}

void RodWorld::set_pose(const Mat3& rotation, Vec3 translation_m) {
  const btMatrix3x3 r = to_bt(rotation);
  const double quarter_m = 0.5 * half_length_m_;
  for (int rod = 0; rod < topo::kRods; ++rod) {
    const topo::IVec3 a = topo::kNodePositionsQ[topo::endcap_node(rod, 0)];
    const topo::IVec3 b = topo::kNodePositionsQ[topo::endcap_node(rod, 1)];
    const btVector3 mid_q(0.5 * (a.x + b.x), 0.5 * (a.y + b.y), 0.5 * (a.z + b.z));
    btTransform pose(r * nominal_rod_basis(rod), r * (quarter_m * mid_q) + bt(translation_m));
    btRigidBody& body = *rods_[rod];
    body.setWorldTransform(pose);
    body.setInterpolationWorldTransform(pose);
    body.setLinearVelocity({0.0, 0.0, 0.0});
    body.setAngularVelocity({0.0, 0.0, 0.0});
    body.setInterpolationLinearVelocity({0.0, 0.0, 0.0});
    body.setInterpolationAngularVelocity({0.0, 0.0, 0.0});
    body.clearForces();
    broadphase_->getOverlappingPairCache()->cleanProxyFromPairs(body.getBroadphaseHandle(),
                                                                dispatcher_.get());
  }
  world_->updateAabbs();
}

void RodWorld::read_nodes(NodeStates& out) const {
  for (int rod = 0; rod < topo::kRods; ++rod) {
    const btRigidBody& body = *rods_[rod];
    const btTransform& pose = body.getWorldTransform();
    const btVector3 half = half_length_m_ * pose.getBasis().getColumn(2);
    const btVector3& v = body.getLinearVelocity();
    const btVector3& w = body.getAngularVelocity();
    out.position_m[topo::endcap_node(rod, 0)] = vec(pose.getOrigin() - half);
    out.position_m[topo::endcap_node(rod, 1)] = vec(pose.getOrigin() + half);
    out.velocity_mps[topo::endcap_node(rod, 0)] = vec(v - w.cross(half));
    out.velocity_mps[topo::endcap_node(rod, 1)] = vec(v + w.cross(half));
  }
}

void RodWorld::read_rod_motion(RodMotions& out) const {
  for (int rod = 0; rod < topo::kRods; ++rod) {
    const btRigidBody& body = *rods_[rod];
    const btMatrix3x3& basis = body.getWorldTransform().getBasis();
    RodMotion& m = out[rod];
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) m.world_from_rod[r][c] = basis[r][c];
    }
    m.centre_velocity_mps = vec(body.getLinearVelocity());
    m.angular_velocity_radps = vec(body.getAngularVelocity());
  }
}

void RodWorld::apply_node_forces(const NodeForces& forces) {
  for (int rod = 0; rod < topo::kRods; ++rod) {
    btRigidBody& body = *rods_[rod];
    const btVector3 half = half_length_m_ * body.getWorldTransform().getBasis().getColumn(2);
    const btVector3 f0 = bt(forces[topo::endcap_node(rod, 0)]);
    const btVector3 f1 = bt(forces[topo::endcap_node(rod, 1)]);
    // Applied as this step's impulse rather than as a force: the update is the same
    // semi-implicit Euler step, but Bullet's friction rows only see the linear part of external
    // forces, not their torque, so cable torques applied as forces make sticking endcaps creep
    // (a resting robot drifted ~1 cm/s on flat ground).
    body.applyCentralImpulse(dt_s_ * (f0 + f1));
    body.applyTorqueImpulse(dt_s_ * half.cross(f1 - f0));
  }
}

void RodWorld::add_velocity(Vec3 delta_mps) {
  for (auto& rod : rods_) rod->setLinearVelocity(rod->getLinearVelocity() + bt(delta_mps));
}

void RodWorld::step() {
  // maxSubSteps = 0: exactly one internal step of dt, no accumulator, no interpolation.
  world_->stepSimulation(dt_s_, 0, dt_s_);
}

double RodWorld::ray_ground_height_m(double x_m, double y_m) const {
  const btVector3 from(x_m, y_m, 1e3);
  const btVector3 to(x_m, y_m, -1e3);
  btCollisionWorld::ClosestRayResultCallback hit(from, to);
  hit.m_collisionFilterGroup = kRodGroup;
  hit.m_collisionFilterMask = kGroundGroup;
  world_->rayTest(from, to, hit);
  return hit.hasHit() ? hit.m_hitPointWorld.z() : -1e300;
}

Vec3 RodWorld::centre_of_mass_m() const {
  btVector3 sum(0.0, 0.0, 0.0);
  for (const auto& rod : rods_) sum += rod->getWorldTransform().getOrigin();
  return vec(sum / static_cast<double>(topo::kRods));
}

}  // namespace sb::sim
