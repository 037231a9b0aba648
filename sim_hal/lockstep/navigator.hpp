#pragma once
// The navigator: knows where the robot is (ground truth here; motion capture on the real robot),
// steps through a list of targets, and tells the boards which way to go in the robot's body frame.
#include <cstdint>
#include <vector>

#include "firmware/protocol/messages.hpp"
#include "sim_hal/vec3.hpp"

namespace sb::sim {

struct Target {
  double x_m = 0.0;
  double y_m = 0.0;
};

class Navigator {
 public:
  // A target counts as reached within reach_radius_m of the centre of mass (horizontally).
  Navigator(std::vector<Target> targets, double reach_radius_m);

  // Updates the current target from the robot's position and returns the goal frame to send.
  // Once the last target is reached the goal frame says stop, and the boards hold.
  fw::proto::GoalMsg update(Vec3 com_m, const Mat3& world_from_body);
  // The two halves of update(), for a caller that tracks every cycle but sends a goal less
  // often (the body-frame rotation is a best fit over all twelve endcaps, not free).
  void track(Vec3 com_m);
  fw::proto::GoalMsg goal(Vec3 com_m, const Mat3& world_from_body);

  // Sum over targets of the distance closed toward each while it was the current one.
  double progress_m() const { return progress_m_; }
  int current_target() const { return current_; }
  int targets_reached() const { return reached_; }
  double distance_to_target_m(Vec3 com_m) const;
  const std::vector<Target>& targets() const { return targets_; }

 private:
  std::vector<Target> targets_;
  double reach_radius_m_;
  int current_ = 0;
  int reached_ = 0;
  bool started_ = false;
  double segment_start_distance_m_ = 0.0;
  double closed_before_segment_m_ = 0.0;
  double progress_m_ = 0.0;
  std::uint8_t sequence_ = 0;
};

}  // namespace sb::sim
