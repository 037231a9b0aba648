#include "sim_hal/physics/rod_clearance.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace sb::sim {

namespace {

// Squared distance between segments p0 + s·d1 and q0 + t·d2 (s, t in [0, 1]), given
// a = |d1|², e = |d2|²: Ericson, Real-Time Collision Detection §5.1.9. The rods are never
// degenerate; parallel pairs are common and handled by the clamp order. Squared so that the
// 15 pairs of every physics step take one square root between them.
double segment_distance_sq(Vec3 p0, Vec3 d1, double a, Vec3 q0, Vec3 d2, double e) {
  const Vec3 r = p0 - q0;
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
  const Vec3 gap = (p0 + s * d1) - (q0 + t * d2);
  return dot(gap, gap);
}

}  // namespace

double segment_distance_m(Vec3 p0, Vec3 p1, Vec3 q0, Vec3 q1) {
  const Vec3 d1 = p1 - p0;
  const Vec3 d2 = q1 - q0;
  return std::sqrt(segment_distance_sq(p0, d1, dot(d1, d1), q0, d2, dot(d2, d2)));
}

double min_rod_clearance_m(const NodeStates& nodes, double rod_radius_m) {
  const auto& p = nodes.position_m;
  std::array<Vec3, topo::kRods> start{};
  std::array<Vec3, topo::kRods> axis{};
  std::array<double, topo::kRods> axis_sq{};
  for (int i = 0; i < topo::kRods; ++i) {
    start[i] = p[topo::endcap_node(i, 0)];
    axis[i] = p[topo::endcap_node(i, 1)] - start[i];
    axis_sq[i] = dot(axis[i], axis[i]);
  }
  double closest_sq = std::numeric_limits<double>::infinity();
  for (int i = 0; i < topo::kRods; ++i) {
    for (int j = i + 1; j < topo::kRods; ++j) {
      closest_sq = std::min(closest_sq, segment_distance_sq(start[i], axis[i], axis_sq[i], start[j],
                                                            axis[j], axis_sq[j]));
    }
  }
  return std::sqrt(closest_sq) - 2.0 * rod_radius_m;
}

void RodClearanceMonitor::sample(const NodeStates& nodes) {
  const double clearance_m = min_rod_clearance_m(nodes, rod_radius_m_);
  stats_.min_clearance_m = std::min(stats_.min_clearance_m, clearance_m);
  if (clearance_m < kContactClearance_m) ++stats_.contacts;
}

}  // namespace sb::sim
