#include "firmware/safety/target_guard.hpp"

#include "firmware/control/agents.hpp"

namespace sb::fw {

TargetGuard::TargetGuard(RestLengthLimits limits, float max_step_m)
    : limits_(limits), max_step_m_(max_step_m < 0.0f ? 0.0f : max_step_m) {}

MuscleCommands TargetGuard::apply(
    bool may_roll, const std::array<float, topo::kMusclesPerStrut>& policy_targets_m,
    const std::array<hal::MuscleFeedback, topo::kMusclesPerStrut>& feedback) {
  const bool entering_hold = !may_roll && !holding_;
  for (int k = 0; k < topo::kMusclesPerStrut; ++k) {
    // The first sign of life of a drive gives the starting point of its commands.
    if (!last_.send[k] && feedback[k].valid) {
      last_.rest_length_m[k] = clamp_rest_length(feedback[k].rest_length_m, limits_);
      last_.send[k] = true;
    }
    if (!last_.send[k]) continue;
    if (entering_hold && feedback[k].valid) {
      last_.rest_length_m[k] = clamp_rest_length(feedback[k].rest_length_m, limits_);
    }
    if (may_roll) {
      const float from = last_.rest_length_m[k];
      float step = clamp_rest_length(policy_targets_m[k], limits_) - from;
      if (step > max_step_m_) step = max_step_m_;
      if (step < -max_step_m_) step = -max_step_m_;
      last_.rest_length_m[k] = clamp_rest_length(from + step, limits_);
    }
  }
  holding_ = !may_roll;
  return last_;
}

}  // namespace sb::fw
