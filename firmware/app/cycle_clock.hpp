#pragma once
// The time of the current control cycle, read from the monotonic clock once per cycle and served
// to the node, its drives and its sensors. One cycle's work needs one instant, and inside the UML
// vcan sandbox every clock read is a system call (no vDSO), costing more than the work itself.
#include <cstdint>

#include "hal/clock.hpp"

namespace sb::fw::app {

class CycleClock final : public hal::Clock {
 public:
  std::uint64_t now_us() const override { return now_us_; }
  void set(std::uint64_t now_us) { now_us_ = now_us; }

 private:
  std::uint64_t now_us_ = 0;
};

}  // namespace sb::fw::app
