// The board clock: CLOCK_MONOTONIC in µs, and absolute-deadline sleeps that signals cannot cut
// short. Checks only lower bounds on time; no test depends on how fast the machine is.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/time.h>

#include <atomic>
#include <ctime>

#include "hal/linux/monotonic_clock.hpp"

namespace sb::hal {
namespace {

std::uint64_t clock_monotonic_us() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::uint64_t>(ts.tv_sec) * 1'000'000u +
         static_cast<std::uint64_t>(ts.tv_nsec) / 1000u;
}

TEST(MonotonicClock, IsClockMonotonicInMicroseconds) {
  MonotonicClock clock;
  const std::uint64_t before = clock_monotonic_us();
  const std::uint64_t now = clock.now_us();
  const std::uint64_t after = clock_monotonic_us();
  EXPECT_LE(before, now);
  EXPECT_LE(now, after);
  std::uint64_t last = clock.now_us();
  for (int i = 0; i < 10'000; ++i) {
    const std::uint64_t t = clock.now_us();
    ASSERT_GE(t, last);
    last = t;
  }
}

// A board's monotonic time passes 2^32 us after 71.6 minutes: the conversions must not truncate
// it, on armhf either, where time_t and long are 32 bits.
TEST(MonotonicClock, ConvertsTimesPastTwoToThe32Microseconds) {
  constexpr std::uint64_t kWrap_us = std::uint64_t{1} << 32;
  for (const std::uint64_t us : {kWrap_us - 1, kWrap_us, kWrap_us + 1, kWrap_us * 3 + 999'999,
                                 std::uint64_t{86'400} * 365 * 30 * 1'000'000}) {
    const timespec ts = us_to_timespec(us);
    EXPECT_EQ(static_cast<std::uint64_t>(ts.tv_sec), us / 1'000'000) << us;
    EXPECT_EQ(static_cast<std::uint64_t>(ts.tv_nsec), (us % 1'000'000) * 1000) << us;
    EXPECT_EQ(timespec_to_us(ts), us);
  }
  timespec ts{};
  ts.tv_sec = 4294;
  ts.tv_nsec = 967'296'999;  // 4294.967296999 s: 2^32 us and 999 ns, which round down
  EXPECT_EQ(timespec_to_us(ts), kWrap_us);
  // The sleep takes a deadline past 2^32 us too: one already passed returns at once.
  const std::uint64_t now = MonotonicClock{}.now_us();
  if (now > kWrap_us) {
    EXPECT_TRUE(monotonic_sleep_until_us(now - kWrap_us));
  }
  EXPECT_TRUE(monotonic_sleep_until_us(0));
}

TEST(MonotonicClock, SleepUntilReachesTheDeadline) {
  MonotonicClock clock;
  std::uint64_t deadline = clock.now_us();
  for (int cycle = 0; cycle < 5; ++cycle) {
    deadline += 10'000;  // the 100 Hz loop
    ASSERT_TRUE(clock.sleep_until_us(deadline));
    EXPECT_GE(clock.now_us(), deadline);
  }
}

TEST(MonotonicClock, PastDeadlineReturnsAtOnce) {
  MonotonicClock clock;
  EXPECT_TRUE(clock.sleep_until_us(0));
  EXPECT_TRUE(clock.sleep_until_us(clock.now_us() - 1));
}

std::atomic<int> g_alarms{0};
void on_alarm(int) {
  g_alarms.fetch_add(1);
}

TEST(MonotonicClock, SignalsDoNotShortenTheSleep) {
  struct sigaction action {};
  action.sa_handler = on_alarm;  // no SA_RESTART: the sleep really sees EINTR
  struct sigaction previous {};
  ASSERT_EQ(sigaction(SIGALRM, &action, &previous), 0);
  itimerval every_2ms{{0, 2000}, {0, 2000}};
  ASSERT_EQ(setitimer(ITIMER_REAL, &every_2ms, nullptr), 0);

  MonotonicClock clock;
  const std::uint64_t deadline = clock.now_us() + 50'000;
  const bool slept = clock.sleep_until_us(deadline);
  const std::uint64_t woke = clock.now_us();

  itimerval off{};
  setitimer(ITIMER_REAL, &off, nullptr);
  sigaction(SIGALRM, &previous, nullptr);
  EXPECT_TRUE(slept);
  EXPECT_GE(woke, deadline);
  EXPECT_GT(g_alarms.load(), 0);
}

}  // namespace
}  // namespace sb::hal
