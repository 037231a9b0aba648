#include "hal/linux/monotonic_clock.hpp"

#include <cerrno>
#include <ctime>

namespace sb::hal {

namespace {
constexpr std::uint64_t kUsPerS = 1'000'000;
}

std::uint64_t monotonic_now_us() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::uint64_t>(ts.tv_sec) * kUsPerS +
         static_cast<std::uint64_t>(ts.tv_nsec) / 1000;
}

bool monotonic_sleep_until_us(std::uint64_t deadline_us) {
  timespec deadline{};
  deadline.tv_sec = static_cast<time_t>(deadline_us / kUsPerS);
  deadline.tv_nsec = static_cast<long>((deadline_us % kUsPerS) * 1000);
  // Retrying after EINTR with the same absolute deadline cannot overshoot, and the loop ends once
  // the deadline has passed (the kernel then returns 0 at once), so it is bounded by time.
  for (;;) {
    const int rc = clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &deadline, nullptr);
    if (rc == 0) return true;
    if (rc != EINTR) return false;
  }
}

}  // namespace sb::hal
