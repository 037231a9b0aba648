#pragma once
// The last word on every muscle command: hold, slew limit, rest-length limits.
//
// Rolling: the command moves from the previous command toward the policy target by at most
// max_step_m per cycle, and always stays within the rest-length limits.
// Holding (any inhibiting fault): on entering hold each muscle's command jumps to where the muscle
// is -- its last valid feedback rest length, else its last command -- and stays there. Stopping is
// never slew-limited; leaving hold slews from the held length.
// A muscle with neither feedback nor a previous command is not commanded at all: any number would
// move it somewhere unknown.
#include <array>

#include "firmware/config.hpp"
#include "firmware/topology/ownership.hpp"
#include "hal/muscle_drive.hpp"

namespace sb::fw {

struct MuscleCommands {
  std::array<float, topo::kMusclesPerStrut> rest_length_m{};
  std::array<bool, topo::kMusclesPerStrut> send{};  // false: leave the drive alone this cycle
};

class TargetGuard {
 public:
  TargetGuard(RestLengthLimits limits, float max_step_m);

  MuscleCommands apply(bool may_roll,
                       const std::array<float, topo::kMusclesPerStrut>& policy_targets_m,
                       const std::array<hal::MuscleFeedback, topo::kMusclesPerStrut>& feedback);

  bool holding() const { return holding_; }

 private:
  RestLengthLimits limits_;
  float max_step_m_;
  bool holding_ = true;
  MuscleCommands last_{};
};

}  // namespace sb::fw
