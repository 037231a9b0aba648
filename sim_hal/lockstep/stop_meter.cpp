#include "sim_hal/lockstep/stop_meter.hpp"

#include <algorithm>
#include <cmath>

#include "firmware/topology/geometry.hpp"

namespace sb::sim {

void StopMeter::start(double start_s, const Vec3& com) {
  *this = StopMeter{};
  last_t_s_ = start_s;
  changed_at_s_ = start_s;
  still_anchor_ = com;
  still_since_s_ = start_s;
}

void StopMeter::update(double t_s, int rest_truth, const Vec3& com, const BoardReports& boards) {
  const double dt_s = std::max(0.0, t_s - last_t_s_);
  last_t_s_ = t_s;

  bool unknown = false;
  for (const BoardReport& b : boards) unknown = unknown || (b.alive && b.face < 0);
  if (unknown) {
    stats_.unknown_state_s += dt_s;
    stats_.unknown_at_end_s += dt_s;
  } else {
    stats_.unknown_at_end_s = 0.0;
  }

  if (rest_truth >= 0 && rest_truth < topo::kFaces) {
    if (rest_face_ >= 0 && rest_truth != rest_face_) {
      stats_.longest_without_state_change_s =
          std::max(stats_.longest_without_state_change_s, t_s - changed_at_s_);
      changed_at_s_ = t_s;
    }
    rest_face_ = rest_truth;
  }

  if (std::hypot(com.x - still_anchor_.x, com.y - still_anchor_.y) > kStillRadius_m) {
    stats_.longest_still_s = std::max(stats_.longest_still_s, t_s - still_since_s_);
    still_anchor_ = com;
    still_since_s_ = t_s;
  }
}

StopStats StopMeter::stats() const {
  StopStats s = stats_;
  s.without_state_change_at_end_s = last_t_s_ - changed_at_s_;
  s.longest_without_state_change_s =
      std::max(s.longest_without_state_change_s, s.without_state_change_at_end_s);
  s.longest_still_s = std::max(s.longest_still_s, last_t_s_ - still_since_s_);
  return s;
}

}  // namespace sb::sim
