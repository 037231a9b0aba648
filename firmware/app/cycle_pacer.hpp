#pragma once
// The 100 Hz schedule of strut-fw: absolute deadlines on a fixed grid, so the period does not
// drift by the time a cycle took. A cycle that starts more than one period late is a missed
// deadline; the schedule then skips the cycles it lost instead of running them back to back, since
// a burst of catch-up steps would only send stale setpoints faster.
#include <cstdint>

namespace sb::fw::app {

class CyclePacer {
 public:
  CyclePacer(std::uint32_t period_us, std::uint64_t start_us)
      : period_us_(period_us), next_us_(start_us + period_us) {}

  // When the next cycle should start.
  std::uint64_t next_deadline_us() const { return next_us_; }

  // A cycle starts at now_us (after sleeping to next_deadline_us()); moves the deadline on. True
  // when it starts on time (no missed deadline): the cycle before it ended within its period.
  bool on_cycle_start(std::uint64_t now_us) {
    const std::uint64_t late_us = now_us > next_us_ ? now_us - next_us_ : 0;
    const bool missed = late_us > period_us_;
    if (missed) {
      const std::uint64_t lost = late_us / period_us_;
      ++missed_deadlines_;
      skipped_cycles_ += lost;
      next_us_ += lost * period_us_;
    }
    if (late_us > max_late_us_) max_late_us_ = late_us;
    next_us_ += period_us_;
    return !missed;
  }

  std::uint64_t missed_deadlines() const { return missed_deadlines_; }
  std::uint64_t skipped_cycles() const { return skipped_cycles_; }
  std::uint64_t max_late_us() const { return max_late_us_; }

 private:
  std::uint64_t period_us_;
  std::uint64_t next_us_;
  std::uint64_t missed_deadlines_ = 0;
  std::uint64_t skipped_cycles_ = 0;
  std::uint64_t max_late_us_ = 0;
};

}  // namespace sb::fw::app
