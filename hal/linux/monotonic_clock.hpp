#pragma once
// hal::Clock on CLOCK_MONOTONIC, plus the absolute-deadline sleep the 100 Hz strut loop uses: an
// absolute deadline does not drift by the time the loop body took, and a signal cannot shorten it.
#include <cstdint>
#include <ctime>

#include "hal/clock.hpp"

namespace sb::hal {

// The conversions between the kernel's timespec and microseconds, exposed for the tests that run
// them past 2^32 us with the target's own timespec (32-bit time_t and long on armhf).
std::uint64_t timespec_to_us(const timespec& ts);
timespec us_to_timespec(std::uint64_t us);

// CLOCK_MONOTONIC in microseconds: the time base of every Linux backend (frame timestamps too).
std::uint64_t monotonic_now_us();

// Sleeps until CLOCK_MONOTONIC reaches deadline_us; returns at once if it already has. Returns
// false only when the kernel refused the sleep for a reason other than a signal.
bool monotonic_sleep_until_us(std::uint64_t deadline_us);

class MonotonicClock final : public Clock {
 public:
  std::uint64_t now_us() const override { return monotonic_now_us(); }
  bool sleep_until_us(std::uint64_t deadline_us) const {
    return monotonic_sleep_until_us(deadline_us);
  }
};

}  // namespace sb::hal
