#include "firmware/navigation/odometry_estimate.hpp"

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
  unexplained_ = 0;
}

LandingResult OdometryEstimate::on_landing(int old_face, int edge_slot, int new_face) {
  if (old_face < 0 || old_face >= topo::kFaces || new_face < 0 || new_face >= topo::kFaces ||
      edge_slot < 0 || edge_slot >= 3) {
    return LandingResult::kBadArgument;
  }
  if (!started()) return LandingResult::kNotStarted;
  LandingResult result = LandingResult::kApplied;
  if (old_face != face_) {
    result = LandingResult::kOldFaceMismatch;
  } else if (table_->step(old_face, edge_slot).new_face != new_face) {
    result = LandingResult::kNotAcrossEdge;
  }
  if (result != LandingResult::kApplied) {
    ++unexplained_;
    face_ = new_face;
    return result;
  }
  const FlopStep& step = table_->step(old_face, edge_slot);
  const float c = std::cos(yaw_rad_);
  const float s = std::sin(yaw_rad_);
  const float dx_m = rod_length_m_ * step.step_x_rods;
  const float dy_m = rod_length_m_ * step.step_y_rods;
  x_m_ += c * dx_m - s * dy_m;
  y_m_ += s * dx_m + c * dy_m;
  yaw_rad_ = wrap_angle_rad(yaw_rad_ + step.yaw_rad);
  face_ = new_face;
  ++flops_;
  return result;
}

Mat3f OdometryEstimate::start_from_body() const {
  if (!started()) return Mat3f{};
  return yaw_rotation(yaw_rad_) * face_ground_frame(face_);
}

}  // namespace sb::fw::nav
