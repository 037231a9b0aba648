#pragma once
// The configured faults as a time-ordered list of events, each due at the first physics step
// boundary at or after its time.
#include <cstdint>
#include <vector>

#include "sim_hal/config/sim_config.hpp"
#include "sim_hal/vec3.hpp"

namespace sb::sim {

struct FaultEvent {
  enum class Kind : std::uint8_t { kImpulse, kStuckMotor, kBrokenCable };
  Kind kind = Kind::kImpulse;
  std::int64_t step = 0;
  int cable = -1;
  Vec3 impulse_Ns{};
};

class FaultSchedule {
 public:
  FaultSchedule(const FaultConfig& config, double physics_dt_s);

  // Calls handle(event) for each event due at or before step boundary `step` (time step·dt)
  // that has not been handled yet.
  template <class Handle>
  void handle_due(std::int64_t step, Handle&& handle) {
    while (next_ < events_.size() && events_[next_].step <= step) handle(events_[next_++]);
  }

 private:
  std::vector<FaultEvent> events_;
  std::size_t next_ = 0;
};

}  // namespace sb::sim
