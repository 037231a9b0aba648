// The board's entropy source (hal/linux/getrandom_entropy.hpp): it fills what it is asked for
// from the kernel, and two draws are not the same bytes (a challenge drawn twice would let a
// recorded command answer the second).
#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <set>

#include "hal/linux/getrandom_entropy.hpp"

namespace sb::hal {
namespace {

TEST(GetrandomEntropy, FillsWhatItIsAskedForAndNeverTheSameTwice) {
  GetrandomEntropy entropy;
  std::set<std::array<std::uint8_t, 6>> seen;
  for (int i = 0; i < 1000; ++i) {
    std::array<std::uint8_t, 6> challenge{};
    ASSERT_TRUE(entropy.fill(challenge));
    EXPECT_TRUE(seen.insert(challenge).second) << "draw " << i << " repeated one";
  }
  std::array<std::uint8_t, 256> large{};
  ASSERT_TRUE(entropy.fill(large));
  int zeros = 0;
  for (const std::uint8_t b : large) zeros += b == 0 ? 1 : 0;
  EXPECT_LT(zeros, 16) << "256 random bytes, about one of them 0";
  std::array<std::uint8_t, 0> none{};
  EXPECT_TRUE(entropy.fill(none));
}

}  // namespace
}  // namespace sb::hal
