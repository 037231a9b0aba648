#include "firmware/navigation/odometry_estimate.hpp"

#include <array>
#include <cmath>
#include <numbers>

namespace sb::fw::nav {

float wrap_angle_rad(float a) {
  constexpr float kPi = std::numbers::pi_v<float>;
  // One remainder, not a loop: bounded whatever the input (a NaN stays NaN).
  a = std::remainder(a, 2.0f * kPi);
  return a <= -kPi ? a + 2.0f * kPi : a;
}

void OdometryEstimate::reset(int start_face) {
  face_ = (start_face >= 0 && start_face < topo::kFaces) ? start_face : -1;
  yaw_rad_ = 0.0f;
  x_m_ = 0.0f;
  y_m_ = 0.0f;
  flops_ = 0;
  vertex_landings_ = 0;
  unexplained_ = 0;
}

namespace {

// The one node two faces share, or -1 when they share none or more than one.
int single_shared_node(int a, int b) {
  int found = -1;
  int count = 0;
  for (const int n : topo::kFaceList[a].nodes) {
    if (topo::kFaceList[b].has(n)) {
      found = n;
      ++count;
    }
  }
  return count == 1 ? found : -1;
}

// The other edge slot of `face` through node v (every face has two), not `slot`.
int other_slot_through(int face, int v, int slot) {
  for (int s = 0; s < 3; ++s) {
    if (s != slot && topo::kFaceList[face].edge(s).has(v)) return s;
  }
  return -1;
}

// Walks the ring of faces around v from `from`, first over edge `slot`, until `to`: the (face,
// slot) of each flop, at most kMaxRing - 1 of them; returns their number, 0 if `to` is not met.
constexpr int kMaxRing = 5;  // faces around a vertex of the icosahedron
int walk_around(int from, int slot, int v, int to, std::array<int, kMaxRing>& faces,
                std::array<int, kMaxRing>& slots) {
  int face = from;
  for (int k = 0; k < kMaxRing - 1; ++k) {
    faces[k] = face;
    slots[k] = slot;
    const int next = face_across(face, slot);
    if (next == to) return k + 1;
    slot = other_slot_through(next, v, shared_edge_slot(next, face));
    face = next;
  }
  return 0;
}

}  // namespace

void OdometryEstimate::apply(const FlopStep& step) {
  const float c = std::cos(yaw_rad_);
  const float s = std::sin(yaw_rad_);
  const float dx_m = rod_length_m_ * step.step_x_rods;
  const float dy_m = rod_length_m_ * step.step_y_rods;
  x_m_ += c * dx_m - s * dy_m;
  y_m_ += s * dx_m + c * dy_m;
  yaw_rad_ = wrap_angle_rad(yaw_rad_ + step.yaw_rad);
  face_ = step.new_face;
  ++flops_;
}

LandingResult OdometryEstimate::on_landing(int old_face, int edge_slot, int new_face) {
  if (old_face < 0 || old_face >= topo::kFaces || new_face < 0 || new_face >= topo::kFaces ||
      edge_slot < 0 || edge_slot >= 3) {
    return LandingResult::kBadArgument;
  }
  if (!started()) return LandingResult::kNotStarted;
  if (old_face == face_) {
    if (table_->step(old_face, edge_slot).new_face == new_face) {
      apply(table_->step(old_face, edge_slot));
      return LandingResult::kApplied;
    }
    const int other = shared_edge_slot(old_face, new_face);
    if (other >= 0) {
      apply(table_->step(old_face, other));
      return LandingResult::kAppliedOtherEdge;
    }
    const int v = single_shared_node(old_face, new_face);
    if (v >= 0) {
      // Both ways round; the ring has 5 faces, so one way is 2 flops and the other 3.
      std::array<int, kMaxRing> faces_a{}, slots_a{}, faces_b{}, slots_b{};
      const int first = other_slot_through(old_face, v, -1);
      const int n_a = walk_around(old_face, first, v, new_face, faces_a, slots_a);
      const int n_b = walk_around(old_face, other_slot_through(old_face, v, first), v, new_face,
                                  faces_b, slots_b);
      const bool use_a = n_a > 0 && (n_b == 0 || n_a < n_b);
      const int n = use_a ? n_a : n_b;
      for (int k = 0; k < n; ++k) {
        apply(table_->step(use_a ? faces_a[k] : faces_b[k], use_a ? slots_a[k] : slots_b[k]));
      }
      if (n > 0) {
        ++vertex_landings_;
        return LandingResult::kAppliedAroundVertex;
      }
    }
  }
  const LandingResult result =
      old_face == face_ ? LandingResult::kNotAdjacent : LandingResult::kOldFaceMismatch;
  ++unexplained_;
  face_ = new_face;
  return result;
}

Mat3f OdometryEstimate::start_from_body() const {
  if (!started()) return Mat3f{};
  return yaw_rotation(yaw_rad_) * face_ground_frame(face_);
}

}  // namespace sb::fw::nav
