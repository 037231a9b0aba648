#include "sim_hal/physics/rod_clearance.hpp"

#include <algorithm>

namespace sb::sim {

double segment_distance_m(Vec3 p0, Vec3 p1, Vec3 q0, Vec3 q1) {
  // Closest points of two segments (Ericson, Real-Time Collision Detection §5.1.9); the rods
  // are never degenerate, but parallel pairs are common and handled by the clamp order.
  const Vec3 d1 = p1 - p0;
  const Vec3 d2 = q1 - q0;
  const Vec3 r = p0 - q0;
  const double a = dot(d1, d1);
  const double e = dot(d2, d2);
  const double f = dot(d2, r);
  const double c = dot(d1, r);
  const double b = dot(d1, d2);
  const double denom = a * e - b * b;
  double s = denom > 1e-12 * a * e ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
  double t = (b * s + f) / e;
  if (t < 0.0) {
    t = 0.0;
    s = std::clamp(-c / a, 0.0, 1.0);
  } else if (t > 1.0) {
    t = 1.0;
    s = std::clamp((b - c) / a, 0.0, 1.0);
  }
  return norm((p0 + s * d1) - (q0 + t * d2));
}

double min_rod_clearance_m(const NodeStates& nodes, double rod_radius_m) {
  const auto& p = nodes.position_m;
  double closest_m = std::numeric_limits<double>::infinity();
  for (int i = 0; i < topo::kRods; ++i) {
    for (int j = i + 1; j < topo::kRods; ++j) {
      closest_m =
          std::min(closest_m, segment_distance_m(p[2 * i], p[2 * i + 1], p[2 * j], p[2 * j + 1]));
    }
  }
  return closest_m - 2.0 * rod_radius_m;
}

void RodClearanceMonitor::sample(const NodeStates& nodes) {
  const double clearance_m = min_rod_clearance_m(nodes, rod_radius_m_);
  stats_.min_clearance_m = std::min(stats_.min_clearance_m, clearance_m);
  if (clearance_m < kContactClearance_m) ++stats_.contacts;
}

}  // namespace sb::sim
