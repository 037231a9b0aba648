// The one freshness rule (firmware/common/freshness.hpp): at both sides of the bound, a stamp
// from the future, "never heard", and across 2^32 us.
#include <gtest/gtest.h>

#include <cstdint>

#include "firmware/common/freshness.hpp"

namespace sb::fw {
namespace {

constexpr std::uint64_t kTimeout_us = 50'000;

TEST(Freshness, FreshUpToTheTimeoutAndStaleOneMicrosecondAfter) {
  constexpr std::uint64_t stamp = 1'000'000;
  EXPECT_TRUE(fresh(stamp, stamp, kTimeout_us));
  EXPECT_TRUE(fresh(stamp, stamp + kTimeout_us, kTimeout_us));
  EXPECT_FALSE(fresh(stamp, stamp + kTimeout_us + 1, kTimeout_us));
  EXPECT_FALSE(older_than(stamp, stamp + kTimeout_us, kTimeout_us));
  EXPECT_TRUE(older_than(stamp, stamp + kTimeout_us + 1, kTimeout_us));
}

TEST(Freshness, AStampLaterThanNowIsFreshNotAHugeAge) {
  EXPECT_TRUE(fresh(2'000'000, 1'000'000, kTimeout_us));
  EXPECT_FALSE(older_than(2'000'000, 1'000'000, kTimeout_us));
}

TEST(Freshness, AZeroTimeoutIsFreshOnlyAtTheSameMicrosecond) {
  EXPECT_TRUE(fresh(5, 5, 0));
  EXPECT_FALSE(fresh(5, 6, 0));
}

TEST(Freshness, AcrossTwoToThe32Microseconds) {
  constexpr std::uint64_t wrap = std::uint64_t{1} << 32;
  EXPECT_TRUE(fresh(wrap - 10'000, wrap + kTimeout_us - 10'000, kTimeout_us));
  EXPECT_FALSE(fresh(wrap - 10'000, wrap + kTimeout_us - 10'000 + 1, kTimeout_us));
}

TEST(Freshness, NeverHeardIsNotFreshEvenAtTimeZero) {
  RxStamp s;
  EXPECT_FALSE(s.heard());
  EXPECT_FALSE(s.fresh(0, kTimeout_us));
  s.note(0);  // time 0 is a real instant, not "never"
  EXPECT_TRUE(s.heard());
  EXPECT_TRUE(s.fresh(kTimeout_us, kTimeout_us));
  EXPECT_FALSE(s.fresh(kTimeout_us + 1, kTimeout_us));
  s.forget();
  EXPECT_FALSE(s.fresh(0, kTimeout_us));
}

TEST(Freshness, UsableAtCompileTime) {
  static_assert(fresh(0, 10, 10) && !fresh(0, 11, 10));
  constexpr RxStamp never{};
  static_assert(!never.fresh(0, 10));
}

}  // namespace
}  // namespace sb::fw
