#pragma once
// Monotonic time in microseconds: the real monotonic clock on a board, simulated time in the
// lockstep runner.
#include <cstdint>

namespace sb::hal {

class Clock {
 public:
  virtual ~Clock() = default;
  virtual std::uint64_t now_us() const = 0;
};

}  // namespace sb::hal
