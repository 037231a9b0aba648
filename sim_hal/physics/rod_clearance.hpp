#pragma once
// Geometry of rod-rod proximity, independent of whether Bullet lets the rods collide, so that the
// same figure shows a crossing with rod-rod contact off and its absence with it on.
#include "sim_hal/physics/node_state.hpp"
#include "sim_hal/physics/rod_contact_stats.hpp"

namespace sb::sim {

// Shortest distance between segments [p0, p1] and [q0, q1].
double segment_distance_m(Vec3 p0, Vec3 p1, Vec3 q0, Vec3 q1);

// Smallest axis-to-axis distance over the 15 rod pairs, minus two rod radii.
double min_rod_clearance_m(const NodeStates& nodes, double rod_radius_m);

class RodClearanceMonitor {
 public:
  // Bullet resolves resting contacts to within about a millimetre of touching, on either side.
  static constexpr double kContactClearance_m = 0.001;

  explicit RodClearanceMonitor(double rod_radius_m) : rod_radius_m_(rod_radius_m) {}
  void sample(const NodeStates& nodes);
  const RodContactStats& stats() const { return stats_; }

 private:
  double rod_radius_m_;
  RodContactStats stats_;
};

}  // namespace sb::sim
