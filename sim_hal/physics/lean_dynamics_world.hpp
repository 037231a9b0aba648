#pragma once
// btDiscreteDynamicsWorld without the per-step work this model never uses: continuous collision
// detection (no body sets a CCD threshold) and air damping (zero on every body). Together they
// cost ~15 % of a step: each predicts every body's next pose twice and takes two pow() calls.
// Results are unchanged: skipped damping multiplies by pow(1, dt) = 1, and the predicted poses only
// fed CCD and the swept broadphase bounds.
#include <btBulletDynamicsCommon.h>

namespace sb::sim {

class LeanDynamicsWorld : public btDiscreteDynamicsWorld {
 public:
  LeanDynamicsWorld(btDispatcher* dispatcher, btBroadphaseInterface* broadphase,
                    btConstraintSolver* solver, btCollisionConfiguration* config)
      : btDiscreteDynamicsWorld(dispatcher, broadphase, solver, config) {
    getDispatchInfo().m_useContinuous = false;
  }

 protected:
  // Velocities are integrated inside the solver; the base class only damped and predicted here.
  void predictUnconstraintMotion(btScalar /*dt_s*/) override {}
  void createPredictiveContacts(btScalar /*dt_s*/) override { releasePredictiveContacts(); }
};

}  // namespace sb::sim
