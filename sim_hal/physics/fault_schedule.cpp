#include "sim_hal/physics/fault_schedule.hpp"

#include <algorithm>
#include <cmath>

namespace sb::sim {
namespace {

std::int64_t step_at(double time_s, double dt_s) {
  // The tolerance keeps a time that is a whole number of steps (5.0 s at 1 ms) on its own step
  // despite rounding in the division.
  return static_cast<std::int64_t>(std::ceil(time_s / dt_s - 1e-9));
}

}  // namespace

FaultSchedule::FaultSchedule(const FaultConfig& config, double dt_s) {
  for (const ImpulseFault& f : config.impulses) {
    events_.push_back({FaultEvent::Kind::kImpulse,
                       step_at(f.time_s, dt_s),
                       -1,
                       {f.impulse_Ns[0], f.impulse_Ns[1], f.impulse_Ns[2]}});
  }
  for (const CableFault& f : config.stuck_motors) {
    events_.push_back({FaultEvent::Kind::kStuckMotor, step_at(f.time_s, dt_s), f.cable, {}});
  }
  for (const CableFault& f : config.broken_cables) {
    events_.push_back({FaultEvent::Kind::kBrokenCable, step_at(f.time_s, dt_s), f.cable, {}});
  }
  // Stable: events due on the same step keep their configured order.
  std::stable_sort(events_.begin(), events_.end(),
                   [](const FaultEvent& a, const FaultEvent& b) { return a.step < b.step; });
}

}  // namespace sb::sim
