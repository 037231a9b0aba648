#include "firmware/safety/target_guard.hpp"

#include <algorithm>

#include "firmware/common/freshness.hpp"
#include "firmware/control/agents.hpp"

namespace sb::fw {
namespace {

float step_toward(float from, float to, float max_step) {
  return from + std::clamp(to - from, -max_step, max_step);
}

}  // namespace

TargetGuard::TargetGuard(RestLengthLimits limits, float max_step_m,
                         std::uint32_t feedback_timeout_us)
    : limits_(limits),
      max_step_m_(max_step_m >= 0.0f ? max_step_m : 0.0f),  // NaN too: no motion at all
      feedback_timeout_us_(feedback_timeout_us) {}

bool TargetGuard::takes_report(const hal::MuscleFeedback& f, std::uint64_t now_us) const {
  // The node's own freshness rule, not the drive's word for it.
  return f.valid && fresh(f.stamp_us, now_us, feedback_timeout_us_) &&
         hal::within_travel(f.rest_length_m);
}

bool TargetGuard::commands_all(
    std::uint64_t now_us,
    const std::array<hal::MuscleFeedback, topo::kMusclesPerStrut>& feedback) const {
  for (int k = 0; k < topo::kMusclesPerStrut; ++k) {
    if (!last_.send[k] && !takes_report(feedback[k], now_us)) return false;
  }
  return true;
}

MuscleCommands TargetGuard::apply(
    std::uint64_t now_us, bool may_roll,
    const std::array<float, topo::kMusclesPerStrut>& policy_targets_m,
    const std::array<hal::MuscleFeedback, topo::kMusclesPerStrut>& feedback) {
  for (int k = 0; k < topo::kMusclesPerStrut; ++k) {
    const hal::MuscleFeedback& f = feedback[k];
    const bool report = takes_report(f, now_us);
    Muscle& m = muscles_[k];
    float& command = last_.rest_length_m[k];
    if (!last_.send[k]) {
      if (!report) continue;
      command = f.rest_length_m;  // where the muscle is: a step of zero
      last_.send[k] = true;
      m.stopped = true;
    } else if (may_roll) {
      // The clamped target lies within the limits, so each step ends within them, or closer
      // to them than the command before.
      command = step_toward(command, clamp_rest_length(policy_targets_m[k], limits_), max_step_m_);
      m.stopped = false;
    } else if (!m.stopped && report && m.have_report) {
      // Holding, the muscle still on its way to the command: bring the command back to it, a
      // step a cycle, while the report is one the muscle can have given -- within a step of the
      // span between its previous report and the command.
      const float span_lo = std::min(m.last_report_m, command);
      const float span_hi = std::max(m.last_report_m, command);
      if (f.rest_length_m >= span_lo - max_step_m_ && f.rest_length_m <= span_hi + max_step_m_) {
        // The muscle is between where it was and its command; never on past the command, never
        // farther outside the limits than the command already is.
        float to = std::clamp(f.rest_length_m, span_lo, span_hi);
        to = std::clamp(to, std::min(limits_.min_m, command), std::max(limits_.max_m, command));
        command = step_toward(command, to, max_step_m_);
        m.stopped = command == to;
      }
    }
    if (report) {
      m.last_report_m = f.rest_length_m;
      m.have_report = true;
    }
  }
  holding_ = !may_roll;
  return last_;
}

}  // namespace sb::fw
