#pragma once
// The last word on every muscle command: hold, slew limit, rest-length limits.
//
// One rule for every change of a command: it moves by at most max_step_m per cycle -- rolling,
// entering hold, holding, leaving hold, and a drive's first report alike. A measured length never
// sets a command; at most it is a place a command steps toward, and only one the muscle can have
// given (one forged muscle_rest_length frame must not yank a muscle).
// - Rolling: the command steps from the previous command toward the policy target, clamped into
//   the rest-length limits.
// - Holding (any inhibiting fault) means stop moving. A muscle still on its way to its command
//   (a drive lags by what its speed limit has not yet covered, or stalls) would go on moving if
//   the command stayed, so the command steps back toward the muscle's fresh report until it is
//   there, then stays, whatever later reports say. A report is only followed while it lies within
//   a step of the span between the muscle's previous report and the command (anything else is no
//   motion toward the command: forged, garbled, or a drive pushed by a load): then the command
//   stays where it was last commanded. With 5 mm steps and a 3 mm/cycle winch the two meet after
//   an eighth of the lag in cycles, the muscle having covered 3/8 of it.
// - No command yet: a muscle is first commanded at its first fresh report (StrutNode's freshness
//   rule, fw::fresh() with FirmwareConfig::feedback_timeout_us, not the drive's valid flag alone)
//   within the drive's travel (hal::kMin/kMaxRestLength_m: anything else is no length a drive
//   can have, so a drive booting outside it, or reported so, is not commanded, and StrutNode
//   reports kFaultDriveFeedback while any muscle is not: commands_all()). That report is the
//   first command, a step of zero, held until the board may roll. A report inside the travel but
//   outside narrower limits (a config file) is stepped into them like any target: a command is
//   within the limits, or on its way into them, each step closer, never farther out.
// - A muscle never freshly reported is not commanded at all: any number would move it somewhere
//   unknown.
#include <array>
#include <cstdint>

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
  TargetGuard(RestLengthLimits limits, float max_step_m, std::uint32_t feedback_timeout_us);

  MuscleCommands apply(std::uint64_t now_us, bool may_roll,
                       const std::array<float, topo::kMusclesPerStrut>& policy_targets_m,
                       const std::array<hal::MuscleFeedback, topo::kMusclesPerStrut>& feedback);

  bool holding() const { return holding_; }
  // Whether apply() with this feedback commands every muscle: each was commanded before, or has
  // a fresh report within the travel now.
  bool commands_all(std::uint64_t now_us,
                    const std::array<hal::MuscleFeedback, topo::kMusclesPerStrut>& feedback) const;

 private:
  bool takes_report(const hal::MuscleFeedback& f, std::uint64_t now_us) const;

  RestLengthLimits limits_;
  float max_step_m_;
  std::uint32_t feedback_timeout_us_;
  struct Muscle {
    float last_report_m = 0.0f;  // the last fresh report within the travel
    bool have_report = false;
    bool stopped = false;  // holding, and the command has come back to the muscle
  };

  bool holding_ = true;
  MuscleCommands last_{};
  std::array<Muscle, topo::kMusclesPerStrut> muscles_{};
};

}  // namespace sb::fw
