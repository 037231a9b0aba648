#include "sim_hal/lockstep/navigator.hpp"

#include <cmath>
#include <stdexcept>

namespace sb::sim {

Navigator::Navigator(std::vector<Target> targets, double reach_radius_m)
    : targets_(std::move(targets)), reach_radius_m_(reach_radius_m) {
  if (targets_.empty()) throw std::invalid_argument("navigator: at least one target is needed");
}

double Navigator::distance_to_target_m(Vec3 com_m) const {
  const Target& t = targets_[static_cast<std::size_t>(current_)];
  return std::hypot(t.x_m - com_m.x, t.y_m - com_m.y);
}

fw::proto::GoalMsg Navigator::update(Vec3 com_m, const Mat3& world_from_body) {
  track(com_m);
  return goal(com_m, world_from_body);
}

void Navigator::track(Vec3 com_m) {
  if (!started_) {
    started_ = true;
    segment_start_distance_m_ = distance_to_target_m(com_m);
  }
  const double distance = distance_to_target_m(com_m);
  progress_m_ = closed_before_segment_m_ + (segment_start_distance_m_ - distance);
  if (distance < reach_radius_m_ && reached_ <= current_) {
    reached_ = current_ + 1;
    if (reached_ < static_cast<int>(targets_.size())) {
      closed_before_segment_m_ = progress_m_;
      ++current_;
      segment_start_distance_m_ = distance_to_target_m(com_m);
    }
  }
}

fw::proto::GoalMsg Navigator::goal(Vec3 com_m, const Mat3& world_from_body) {
  const Target& t = targets_[static_cast<std::size_t>(current_)];
  Vec3 world_dir{t.x_m - com_m.x, t.y_m - com_m.y, 0.0};
  const double n = norm(world_dir);
  fw::proto::GoalMsg goal;
  goal.sequence = sequence_++;
  if (reached_ == static_cast<int>(targets_.size()) || n < 1e-9) {
    goal.valid = false;  // arrived: the boards hold where they are
    return goal;
  }
  world_dir = (1.0 / n) * world_dir;
  // body = R^T world
  Vec3 body{};
  body.x = world_from_body[0][0] * world_dir.x + world_from_body[1][0] * world_dir.y;
  body.y = world_from_body[0][1] * world_dir.x + world_from_body[1][1] * world_dir.y;
  body.z = world_from_body[0][2] * world_dir.x + world_from_body[1][2] * world_dir.y;
  goal.direction_body = {static_cast<float>(body.x), static_cast<float>(body.y),
                         static_cast<float>(body.z)};
  goal.valid = true;
  return goal;
}

}  // namespace sb::sim
