#pragma once
// The one freshness rule of the boards, used by StrutNode, the CAN drives and the simulator's
// instruments alike: a stamp is fresh while it is at most timeout_us old. A stamp later than now
// (a kernel receive stamp taken after the cycle read its clock, a clock read on another thread)
// is fresh rather than a huge unsigned age. "Never heard" is its own fact (RxStamp), never a
// stamp of 0: time 0 is a valid instant of a monotonic clock.
#include <cstdint>

namespace sb::fw {

constexpr bool fresh(std::uint64_t stamp_us, std::uint64_t now_us, std::uint64_t timeout_us) {
  return now_us <= stamp_us || now_us - stamp_us <= timeout_us;
}

constexpr bool older_than(std::uint64_t stamp_us, std::uint64_t now_us, std::uint64_t timeout_us) {
  return !fresh(stamp_us, now_us, timeout_us);
}

// When something was last heard, if ever.
class RxStamp {
 public:
  constexpr void note(std::uint64_t rx_us) {
    heard_ = true;
    rx_us_ = rx_us;
  }
  constexpr void forget() { heard_ = false; }
  constexpr bool heard() const { return heard_; }
  constexpr std::uint64_t rx_us() const { return rx_us_; }
  // Heard, and at most timeout_us before now_us.
  constexpr bool fresh(std::uint64_t now_us, std::uint64_t timeout_us) const {
    return heard_ && sb::fw::fresh(rx_us_, now_us, timeout_us);
  }

 private:
  bool heard_ = false;
  std::uint64_t rx_us_ = 0;
};

}  // namespace sb::fw
