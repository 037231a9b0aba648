// Proves the safety layer: slew and rest-length limits on every command, an immediate hold at the
// muscles' current lengths, the e-stop latch and its deliberate release, which faults inhibit.
#include <gtest/gtest.h>

#include <cmath>

#include "firmware/safety/estop_latch.hpp"
#include "firmware/safety/fault_word.hpp"
#include "firmware/safety/target_guard.hpp"

namespace sb::fw {
namespace {

using Feedback = std::array<hal::MuscleFeedback, topo::kMusclesPerStrut>;
using Targets = std::array<float, topo::kMusclesPerStrut>;

Feedback feedback_at(float rest_length_m, bool valid = true) {
  Feedback fb{};
  for (auto& f : fb) {
    f.rest_length_m = rest_length_m;
    f.valid = valid;
  }
  return fb;
}

constexpr float kStep_m = 0.005f;

TEST(TargetGuard, SlewsTowardTheTargetAndNeverOvershoots) {
  TargetGuard g(RestLengthLimits{}, kStep_m);
  float prev = 0.8f;
  MuscleCommands c;
  for (int cycle = 0; cycle < 100; ++cycle) {
    c = g.apply(true, Targets{1.0f, 0.7f, 0.8f, 0.8025f}, feedback_at(0.8f));
    EXPECT_LE(std::fabs(c.rest_length_m[0] - prev), kStep_m + 1e-6f);
    EXPECT_LE(c.rest_length_m[0], 1.0f);
    EXPECT_GE(c.rest_length_m[1], 0.7f);
    prev = c.rest_length_m[0];
  }
  EXPECT_FLOAT_EQ(c.rest_length_m[0], 1.0f);
  EXPECT_FLOAT_EQ(c.rest_length_m[1], 0.7f);
  EXPECT_FLOAT_EQ(c.rest_length_m[2], 0.8f);
  EXPECT_FLOAT_EQ(c.rest_length_m[3], 0.8025f);
  for (bool s : c.send) EXPECT_TRUE(s);
}

TEST(TargetGuard, NeverCommandsOutsideTheRestLengthLimits) {
  const RestLengthLimits limits{0.6f, 1.1f};
  TargetGuard g(limits, 1.0f);
  auto c = g.apply(true, Targets{2.0f, 0.1f, NAN, 1.1f}, feedback_at(1.3f));
  EXPECT_FLOAT_EQ(c.rest_length_m[0], 1.1f);
  EXPECT_FLOAT_EQ(c.rest_length_m[1], 0.6f);
  EXPECT_FLOAT_EQ(c.rest_length_m[2], 0.6f);
  c = g.apply(false, Targets{}, feedback_at(1.3f));
  for (float v : c.rest_length_m) {
    EXPECT_GE(v, limits.min_m);
    EXPECT_LE(v, limits.max_m);
  }
}

TEST(TargetGuard, HoldStopsAtTheMeasuredLengthAtOnceAndResumesFromThere) {
  TargetGuard g(RestLengthLimits{}, kStep_m);
  for (int i = 0; i < 10; ++i) g.apply(true, Targets{1.0f, 1.0f, 1.0f, 1.0f}, feedback_at(0.8f));
  // Commanded 0.85 by now; the motor lags at 0.82.
  auto c = g.apply(false, Targets{1.0f, 1.0f, 1.0f, 1.0f}, feedback_at(0.82f));
  EXPECT_TRUE(g.holding());
  EXPECT_FLOAT_EQ(c.rest_length_m[0], 0.82f) << "the stop is not slew limited";
  c = g.apply(false, Targets{1.0f, 1.0f, 1.0f, 1.0f}, feedback_at(0.83f));
  EXPECT_FLOAT_EQ(c.rest_length_m[0], 0.82f) << "the hold point is captured once";
  c = g.apply(true, Targets{1.0f, 1.0f, 1.0f, 1.0f}, feedback_at(0.82f));
  EXPECT_FLOAT_EQ(c.rest_length_m[0], 0.82f + kStep_m);
}

TEST(TargetGuard, HoldWithoutFeedbackKeepsTheLastCommand) {
  TargetGuard g(RestLengthLimits{}, kStep_m);
  for (int i = 0; i < 4; ++i) g.apply(true, Targets{1.0f, 1.0f, 1.0f, 1.0f}, feedback_at(0.8f));
  const auto c = g.apply(false, Targets{}, feedback_at(0.95f, false));
  EXPECT_FLOAT_EQ(c.rest_length_m[0], 0.8f + 4 * kStep_m);
}

TEST(TargetGuard, ADriveNeverHeardFromIsNeverCommanded) {
  TargetGuard g(RestLengthLimits{}, kStep_m);
  Feedback fb = feedback_at(0.9f);
  fb[2].valid = false;
  auto c = g.apply(true, Targets{1.0f, 1.0f, 1.0f, 1.0f}, fb);
  EXPECT_TRUE(c.send[0]);
  EXPECT_FALSE(c.send[2]);
  fb[2].valid = true;
  c = g.apply(true, Targets{1.0f, 1.0f, 1.0f, 1.0f}, fb);
  EXPECT_TRUE(c.send[2]);
  EXPECT_FLOAT_EQ(c.rest_length_m[2], 0.9f + kStep_m) << "starts from where the drive is";
}

TEST(EstopLatch, LatchesUntilAKeyedClearForThisBoard) {
  EstopLatch e;
  EXPECT_FALSE(e.latched());
  e.on_estop({.stop = false}, 1000);
  EXPECT_FALSE(e.latched());
  EXPECT_FALSE(e.asserted(1000)) << "stop = 0 asserts nothing";
  e.on_estop({.stop = true, .source_node = 10}, 2000);
  EXPECT_TRUE(e.latched());
  EXPECT_EQ(e.source(), 10);
  e.on_estop({.stop = true, .source_node = 11}, 3000);
  EXPECT_EQ(e.source(), 10) << "the first source is the one that stopped the board";
  e.on_estop({.stop = false}, 4000);
  EXPECT_TRUE(e.latched()) << "stop = 0 is not a release";
  // Who may clear it (a signed clear faults command) is the CommandServer's to check.
  e.clear();
  EXPECT_FALSE(e.latched());
  EXPECT_EQ(e.source(), kEstopSourceNone);
  e.clear();
  EXPECT_FALSE(e.latched());
}

TEST(EstopLatch, AssertsForThreeRepeatPeriodsAfterTheLastFrame) {
  static_assert(kEstopRepeatPeriod_us == 100'000u, "the message table's estop period");
  static_assert(kEstopAssertTimeout_us == 300'000u);
  EstopLatch e;
  constexpr std::uint64_t t0 = 5'000'000;
  e.on_estop({.stop = true, .source_node = 3}, t0);
  EXPECT_TRUE(e.asserted(t0));
  EXPECT_TRUE(e.asserted(t0 + kEstopAssertTimeout_us)) << "at the bound: still asserting";
  EXPECT_FALSE(e.asserted(t0 + kEstopAssertTimeout_us + 1)) << "past it: ended";
  e.on_estop({.stop = true, .source_node = 3}, t0 + 250'000);
  EXPECT_TRUE(e.asserted(t0 + kEstopAssertTimeout_us + 1)) << "a repeat renews it";
  e.clear();
  EXPECT_TRUE(e.asserted(t0 + 300'000)) << "a clear does not end a source that repeats";
}

TEST(EstopLatch, BootHoldEndsInTheFirstCycleThatHearsTheRobotClear) {
  constexpr std::uint64_t boot = 1'000'000;
  EstopLatch e;
  e.on_boot(boot);
  EXPECT_TRUE(e.holds());
  EXPECT_TRUE(e.boot_held());
  EXPECT_FALSE(e.latched()) << "not the e-stop bit: six boards booting together must release";
  EXPECT_EQ(e.source(), kEstopSourceBootHold);
  e.update(boot + 10'000, false, false);
  EXPECT_TRUE(e.boot_held()) << "no peer heard yet";
  e.update(boot + 20'000, true, true);
  EXPECT_TRUE(e.boot_held()) << "a fresh peer reports the e-stop bit";
  e.update(boot + 30'000, true, false);
  EXPECT_FALSE(e.holds()) << "first clear cycle";
  EXPECT_EQ(e.source(), kEstopSourceNone);
  e.update(boot + 40'000, true, true);
  EXPECT_FALSE(e.holds()) << "released: a peer's (stale) e-stop bit never holds it again";
}

TEST(EstopLatch, ALoneBoardListensAWholeAssertTimeout) {
  constexpr std::uint64_t boot = 1'000'000;
  EstopLatch e;
  e.on_boot(boot);
  e.update(boot + kEstopAssertTimeout_us - 1, false, false);
  EXPECT_TRUE(e.boot_held());
  e.update(boot + kEstopAssertTimeout_us, false, false);
  EXPECT_FALSE(e.boot_held());
}

TEST(EstopLatch, BootHoldLastsWhileARepeatedFrameIsHeard) {
  constexpr std::uint64_t boot = 1'000'000;
  EstopLatch e;
  e.on_boot(boot);
  e.on_estop({.stop = true, .source_node = 10}, boot + 50'000);
  EXPECT_EQ(e.source(), 10) << "a frame latches and names its source";
  const std::uint64_t quiet = boot + 50'000 + kEstopAssertTimeout_us;
  e.update(quiet, true, false);
  EXPECT_TRUE(e.boot_held()) << "the frame is still within its timeout";
  e.update(quiet + 1, true, false);
  EXPECT_FALSE(e.boot_held());
  EXPECT_TRUE(e.latched()) << "the frame's latch stays until a signed clear";
}

TEST(EstopLatch, AClearAlsoEndsTheBootHold) {
  EstopLatch e;
  e.on_boot(0);
  e.clear();
  EXPECT_FALSE(e.holds());
  e.update(10'000, true, true);
  EXPECT_FALSE(e.holds()) << "a board that saw the robot cleared ignores the peers' old bits";
}

TEST(FaultWord, ReportBitsDoNotStopRolling) {
  EXPECT_TRUE(may_roll(0));
  EXPECT_TRUE(may_roll(kFaultPoolInvalid | kFaultBusError));
  // One strut's stale contacts degrade the estimate but the other five still name the face; two
  // stale struts make the face unknown, and that bit stops the board.
  EXPECT_TRUE(may_roll(kFaultStaleContacts));
  for (std::uint8_t bit :
       {kFaultEstop, kFaultUnknownState, kFaultNoGoal, kFaultDriveFeedback, kFaultSensorInvalid}) {
    EXPECT_FALSE(may_roll(bit)) << int(bit);
  }
}

}  // namespace
}  // namespace sb::fw
