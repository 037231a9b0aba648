#include "hal/linux/monotonic_clock.hpp"

#include <cerrno>
#include <ctime>

namespace sb::hal {

namespace {
constexpr std::uint64_t kUsPerS = 1'000'000;
}

std::uint64_t timespec_to_us(const timespec& ts) {
  return static_cast<std::uint64_t>(ts.tv_sec) * kUsPerS +
         static_cast<std::uint64_t>(ts.tv_nsec) / 1000;
}

timespec us_to_timespec(std::uint64_t us) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(us / kUsPerS);
  ts.tv_nsec = static_cast<long>((us % kUsPerS) * 1000);
  return ts;
}

std::uint64_t monotonic_now_us() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return timespec_to_us(ts);
}

bool monotonic_sleep_until_us(std::uint64_t deadline_us) {
  const timespec deadline = us_to_timespec(deadline_us);
  // Retrying after EINTR with the same absolute deadline cannot overshoot, and the loop ends once
  // the deadline has passed (the kernel then returns 0 at once), so it is bounded by time.
  for (;;) {
    const int rc = clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &deadline, nullptr);
    if (rc == 0) return true;
    if (rc != EINTR) return false;
  }
}

}  // namespace sb::hal
