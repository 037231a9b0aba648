// Proves the safety layer: slew and rest-length limits on every change of a command (entering
// hold and a drive's first report included), the e-stop latch and its deliberate release, which
// faults inhibit.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "firmware/control/flop_edge.hpp"
#include "firmware/safety/estop_latch.hpp"
#include "firmware/safety/fault_word.hpp"
#include "firmware/safety/target_guard.hpp"
#include "firmware/topology/faces.hpp"
#include "tests/unit/strut_bench.hpp"

namespace sb::fw {
namespace {

using Feedback = std::array<hal::MuscleFeedback, topo::kMusclesPerStrut>;
using Targets = std::array<float, topo::kMusclesPerStrut>;

constexpr float kStep_m = 0.005f;
constexpr std::uint32_t kTimeout_us = 100'000;
constexpr std::uint64_t kNow_us = 5'000'000;
constexpr float kTravelMin_m = static_cast<float>(hal::kMinRestLength_m);
constexpr float kTravelMax_m = static_cast<float>(hal::kMaxRestLength_m);

Feedback feedback_at(float rest_length_m, bool valid = true, std::uint64_t stamp_us = kNow_us) {
  Feedback fb{};
  for (auto& f : fb) {
    f.rest_length_m = rest_length_m;
    f.valid = valid;
    f.stamp_us = stamp_us;
  }
  return fb;
}

Targets all(float v) {
  return Targets{v, v, v, v};
}

TargetGuard guard(RestLengthLimits limits = {}, float step_m = kStep_m) {
  return TargetGuard(limits, step_m, kTimeout_us);
}

TEST(TargetGuard, SlewsTowardTheTargetAndNeverOvershoots) {
  TargetGuard g = guard();
  float prev = 0.8f;
  MuscleCommands c;
  for (int cycle = 0; cycle < 100; ++cycle) {
    c = g.apply(kNow_us, true, Targets{1.0f, 0.7f, 0.8f, 0.8025f}, feedback_at(0.8f));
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

TEST(TargetGuard, ATargetOneStepAwayIsReachedInOneCycleAndOneBeyondIsNot) {
  // Powers of two: the sums are exact, so the bound is tested at the bound.
  constexpr float kExactStep_m = 0.0078125f;
  TargetGuard g = guard({}, kExactStep_m);
  g.apply(kNow_us, false, all(0.75f), feedback_at(0.75f));  // starts at 0.75
  const Targets t{0.75f + kExactStep_m, 0.75f - kExactStep_m, 0.75f + 2 * kExactStep_m,
                  0.75f - 2 * kExactStep_m};
  const auto c = g.apply(kNow_us, true, t, feedback_at(0.75f));
  EXPECT_EQ(c.rest_length_m[0], 0.75f + kExactStep_m) << "exactly one step: taken whole";
  EXPECT_EQ(c.rest_length_m[1], 0.75f - kExactStep_m);
  EXPECT_EQ(c.rest_length_m[2], 0.75f + kExactStep_m) << "beyond one step: one step";
  EXPECT_EQ(c.rest_length_m[3], 0.75f - kExactStep_m);
}

TEST(TargetGuard, NeverCommandsOutsideTheRestLengthLimits) {
  const RestLengthLimits limits{0.6f, 1.1f};
  TargetGuard g = guard(limits, 1.0f);
  g.apply(kNow_us, false, Targets{}, feedback_at(1.0f));
  auto c = g.apply(kNow_us, true, Targets{2.0f, 0.1f, NAN, 1.1f}, feedback_at(1.3f));
  EXPECT_FLOAT_EQ(c.rest_length_m[0], 1.1f) << "above the top: the top";
  EXPECT_FLOAT_EQ(c.rest_length_m[1], 0.6f) << "below the bottom: the bottom";
  EXPECT_FLOAT_EQ(c.rest_length_m[2], 0.6f) << "NaN: the short end";
  EXPECT_FLOAT_EQ(c.rest_length_m[3], 1.1f) << "at the top: taken";
  c = g.apply(kNow_us, true, Targets{1.1f, 0.6f, 0.6f, std::nextafter(1.1f, 2.0f)},
              feedback_at(1.3f));
  EXPECT_FLOAT_EQ(c.rest_length_m[1], 0.6f) << "at the bottom: taken";
  EXPECT_FLOAT_EQ(c.rest_length_m[3], 1.1f) << "just above the top: the top";
  c = g.apply(kNow_us, false, Targets{}, feedback_at(1.3f));
  for (float v : c.rest_length_m) {
    EXPECT_GE(v, limits.min_m);
    EXPECT_LE(v, limits.max_m);
  }
}

float step_toward(float from, float to, float max_step) {
  return from + std::clamp(to - from, -max_step, max_step);
}

constexpr float kWinchStep_m = 0.003f;  // 0.3 m/s: the fastest motor, slower than the slew limit

TEST(TargetGuard, HoldStepsBackToALaggingMuscleThenStays) {
  TargetGuard g = guard();
  float winch = 0.8f;
  MuscleCommands c;
  for (int i = 0; i < 12; ++i) {
    c = g.apply(kNow_us, true, all(1.0f), feedback_at(winch));
    winch = step_toward(winch, c.rest_length_m[0], kWinchStep_m);
  }
  float command = c.rest_length_m[0];
  EXPECT_NEAR(command, 0.855f, 1e-5f);
  EXPECT_NEAR(winch, 0.833f, 1e-5f) << "22 mm behind";
  const float stopped_at = winch;
  bool met = false;
  for (int cycle = 0; cycle < 20 && !met; ++cycle) {
    c = g.apply(kNow_us, false, all(1.0f), feedback_at(winch));
    EXPECT_TRUE(g.holding());
    EXPECT_LE(std::fabs(c.rest_length_m[0] - command), kStep_m + 1e-6f) << "a step at most";
    EXPECT_LE(c.rest_length_m[0], command) << "back toward the muscle, never on";
    command = c.rest_length_m[0];
    met = command == winch;
    winch = step_toward(winch, command, kWinchStep_m);
  }
  ASSERT_TRUE(met) << "command and muscle meet";
  EXPECT_NEAR(winch - stopped_at, 0.007f, 1e-5f) << "the muscle went on 7 mm, not 22";
  for (float later : {winch + 0.003f, winch - 0.003f, 1.1f}) {
    c = g.apply(kNow_us, false, all(1.0f), feedback_at(later));
    EXPECT_EQ(c.rest_length_m[0], command) << later << ": stopped, no report moves it again";
  }
}

TEST(TargetGuard, HoldFollowsOnlyAReportTheMuscleCanHaveGiven) {
  // A stalled winch: the reports stay at 0.8 while the command runs on to 0.85.
  const auto hold_after_stall = [] {
    TargetGuard g = guard();
    for (int i = 0; i < 11; ++i) g.apply(kNow_us, true, all(1.0f), feedback_at(0.8f));
    return g;
  };
  TargetGuard probe = hold_after_stall();
  const float command =
      probe.apply(kNow_us, false, all(1.0f), feedback_at(0.8f, false)).rest_length_m[0];
  EXPECT_NEAR(command, 0.85f, 1e-5f);
  // The span between the previous report and the command, widened by a step.
  const float lo = std::min(0.8f, command) - kStep_m;
  const float hi = std::max(0.8f, command) + kStep_m;
  for (float forged : {1.1f, 0.6f, std::nextafter(lo, 0.0f), std::nextafter(hi, 2.0f)}) {
    TargetGuard g = hold_after_stall();
    const auto c = g.apply(kNow_us, false, all(1.0f), feedback_at(forged));
    for (float v : c.rest_length_m) EXPECT_EQ(v, command) << forged << ": not followed";
  }
  for (float plausible : {lo, 0.8f}) {
    TargetGuard g = hold_after_stall();
    const auto c = g.apply(kNow_us, false, all(1.0f), feedback_at(plausible));
    for (float v : c.rest_length_m) EXPECT_NEAR(v, command - kStep_m, 1e-6f) << plausible;
  }
  TargetGuard g = hold_after_stall();
  const auto c = g.apply(kNow_us, false, all(1.0f), feedback_at(hi));
  for (float v : c.rest_length_m) EXPECT_NEAR(v, command, 1e-6f) << "past the command: stays";
}

TEST(TargetGuard, HoldNeverStepsFartherOutOfTheLimits) {
  const RestLengthLimits limits{0.7f, 1.0f};
  TargetGuard g = guard(limits);
  g.apply(kNow_us, false, all(0.8f), feedback_at(0.65f));  // first report: 0.65, outside
  for (int i = 0; i < 4; ++i) {
    g.apply(kNow_us, true, all(0.8f), feedback_at(0.65f + 0.003f * static_cast<float>(i)));
  }
  // Commanded 0.67, still outside; the winch lags at 0.662.
  const auto c = g.apply(kNow_us, false, all(0.8f), feedback_at(0.662f));
  for (float v : c.rest_length_m) {
    EXPECT_NEAR(v, 0.65f + 4 * kStep_m, 1e-6f) << "not back out toward the lagging muscle";
  }
}

TEST(TargetGuard, LeavingHoldSlewsFromTheHeldCommand) {
  TargetGuard g = guard();
  // Started at 0.8, three steps to 0.815, then a hold with a report no muscle there can give.
  for (int i = 0; i < 4; ++i) g.apply(kNow_us, true, all(1.0f), feedback_at(0.8f));
  auto c = g.apply(kNow_us, false, all(1.0f), feedback_at(1.1f));
  for (float v : c.rest_length_m) EXPECT_NEAR(v, 0.8f + 3 * kStep_m, 1e-6f) << "held";
  c = g.apply(kNow_us, true, all(0.6f), feedback_at(1.1f));
  EXPECT_FALSE(g.holding());
  for (float v : c.rest_length_m) EXPECT_NEAR(v, 0.8f + 2 * kStep_m, 1e-6f) << "one step down";
}

TEST(TargetGuard, RollingNeverFollowsTheReportedLength) {
  TargetGuard g = guard();
  g.apply(kNow_us, true, all(0.8f), feedback_at(0.8f));
  const auto c = g.apply(kNow_us, true, all(0.8f), feedback_at(0.6f));  // one forged frame
  for (float v : c.rest_length_m) EXPECT_FLOAT_EQ(v, 0.8f);
}

TEST(TargetGuard, HoldWithoutFeedbackKeepsTheLastCommand) {
  TargetGuard g = guard();
  for (int i = 0; i < 4; ++i) g.apply(kNow_us, true, all(1.0f), feedback_at(0.8f));
  const auto c = g.apply(kNow_us, false, Targets{}, feedback_at(0.8f, false));
  EXPECT_FLOAT_EQ(c.rest_length_m[0], 0.8f + 3 * kStep_m)
      << "an invalid report is followed by nothing";
  for (bool s : c.send) EXPECT_TRUE(s) << "a held muscle is still commanded";
}

TEST(TargetGuard, ADriveNeverHeardFromIsNeverCommanded) {
  TargetGuard g = guard();
  Feedback fb = feedback_at(0.9f);
  fb[2].valid = false;
  auto c = g.apply(kNow_us, true, all(1.0f), fb);
  EXPECT_TRUE(c.send[0]);
  EXPECT_FALSE(c.send[2]);
  fb[2].valid = true;
  c = g.apply(kNow_us, true, all(1.0f), fb);
  EXPECT_TRUE(c.send[2]);
  EXPECT_EQ(c.rest_length_m[2], 0.9f) << "starts where the drive is: a step of zero";
  c = g.apply(kNow_us, true, all(1.0f), fb);
  EXPECT_FLOAT_EQ(c.rest_length_m[2], 0.9f + kStep_m) << "then slews";
}

TEST(TargetGuard, TheFirstReportIsTheFirstCommandEvenWhileHolding) {
  TargetGuard g = guard();
  const auto c = g.apply(kNow_us, false, all(1.0f), feedback_at(0.95f));
  for (int k = 0; k < topo::kMusclesPerStrut; ++k) {
    EXPECT_TRUE(c.send[k]);
    EXPECT_EQ(c.rest_length_m[k], 0.95f) << "a step of zero";
  }
}

TEST(TargetGuard, OnlyAFreshReportStartsACommand) {
  TargetGuard g = guard();
  Feedback fb = feedback_at(0.9f);
  fb[0].stamp_us = kNow_us - kTimeout_us;      // at the bound: fresh
  fb[1].stamp_us = kNow_us - kTimeout_us - 1;  // past it: stale, though the drive says valid
  fb[2].stamp_us = kNow_us + 2'000;            // stamped after the cycle's clock read: fresh
  fb[3].valid = false;                         // the drive says invalid
  auto c = g.apply(kNow_us, false, all(1.0f), fb);
  EXPECT_TRUE(c.send[0]);
  EXPECT_FALSE(c.send[1]);
  EXPECT_TRUE(c.send[2]);
  EXPECT_FALSE(c.send[3]);
  fb[1].stamp_us = kNow_us;
  fb[1].rest_length_m = 0.7f;
  c = g.apply(kNow_us, false, all(1.0f), fb);
  EXPECT_TRUE(c.send[1]);
  EXPECT_EQ(c.rest_length_m[1], 0.7f) << "the fresh report, not the stale one";
}

TEST(TargetGuard, AReportOutsideTheDrivesTravelStartsNothing) {
  TargetGuard g = guard();
  Feedback fb = feedback_at(0.9f);
  fb[0].rest_length_m = kTravelMin_m;                        // at the bottom: taken
  fb[1].rest_length_m = std::nextafter(kTravelMin_m, 0.0f);  // just below: not
  fb[2].rest_length_m = kTravelMax_m;                        // at the top: taken
  fb[3].rest_length_m = std::nextafter(kTravelMax_m, 2.0f);  // just above: not
  auto c = g.apply(kNow_us, true, all(0.9f), fb);
  EXPECT_TRUE(c.send[0]);
  EXPECT_FALSE(c.send[1]) << "a booting drive's 0.1 m is no step of 0.5 m";
  EXPECT_TRUE(c.send[2]);
  EXPECT_FALSE(c.send[3]);
  EXPECT_EQ(c.rest_length_m[0], kTravelMin_m);
  EXPECT_EQ(c.rest_length_m[2], kTravelMax_m);
  fb[1].rest_length_m = NAN;
  c = g.apply(kNow_us, true, all(0.9f), fb);
  EXPECT_FALSE(c.send[1]) << "NaN";
}

TEST(TargetGuard, AMuscleOutsideNarrowerLimitsComesInInSlewSteps) {
  const RestLengthLimits limits{0.7f, 1.0f};
  TargetGuard g = guard(limits);
  Feedback fb = feedback_at(0.65f);
  fb[1].rest_length_m = 1.05f;
  auto c = g.apply(kNow_us, false, all(0.8f), fb);
  EXPECT_EQ(c.rest_length_m[0], 0.65f) << "held where it is, not yanked to the limit";
  EXPECT_EQ(c.rest_length_m[1], 1.05f);
  float prev0 = c.rest_length_m[0];
  float prev1 = c.rest_length_m[1];
  for (int cycle = 0; cycle < 30; ++cycle) {
    c = g.apply(kNow_us, true, all(0.8f), fb);
    EXPECT_LE(std::fabs(c.rest_length_m[0] - prev0), kStep_m + 1e-6f);
    EXPECT_GT(c.rest_length_m[0], prev0) << "each step closer to the limits";
    EXPECT_LE(std::fabs(c.rest_length_m[1] - prev1), kStep_m + 1e-6f);
    EXPECT_LT(c.rest_length_m[1], prev1);
    prev0 = c.rest_length_m[0];
    prev1 = c.rest_length_m[1];
  }
  EXPECT_GE(c.rest_length_m[0], limits.min_m);
  EXPECT_LE(c.rest_length_m[1], limits.max_m);
}

TEST(TargetGuard, ACommandedMuscleWhoseDriveFallsSilentKeepsItsCommand) {
  TargetGuard g = guard();
  g.apply(kNow_us, true, all(1.0f), feedback_at(0.8f));
  g.apply(kNow_us, true, all(1.0f), feedback_at(0.8f));
  const auto c =
      g.apply(kNow_us + 10 * kTimeout_us, false, all(1.0f), feedback_at(0.8f, true, kNow_us));
  for (int k = 0; k < topo::kMusclesPerStrut; ++k) {
    EXPECT_TRUE(c.send[k]);
    EXPECT_FLOAT_EQ(c.rest_length_m[k], 0.8f + kStep_m);
  }
}

// In the node: a drive that boots outside its travel is never commanded, and its board says so
// (kFaultDriveFeedback, which holds it) until the drive reports a length it can have.
TEST(TargetGuardInTheNode, ADriveBootingOutsideItsTravelHoldsTheBoardUntilItReportsInside) {
  test::StrutBench b(0);
  b.drives[1].command_rest_length(std::nextafter(kTravelMin_m, 0.0f));  // where it boots
  const int set_up = b.drives[1].commands;
  ASSERT_TRUE(b.node.init());
  b.set_contacts(topo::face_node_mask(0));
  b.set_goal(to_vec3f(topo::kFaceList[0].edge_outward_x6(0)));
  b.cycle(20);
  EXPECT_EQ(b.drives[1].commands, set_up) << "never commanded";
  EXPECT_NE(b.node.telemetry().fault_word & kFaultDriveFeedback, 0);
  EXPECT_GT(b.drives[0].commands, 0) << "the others are held where they are";
  EXPECT_EQ(b.drives[0].last_command_m, 0.85f);
  b.drives[1].command_rest_length(kTravelMin_m);  // at the bottom of its travel now
  const int inside = b.drives[1].commands;
  b.cycle(20);
  EXPECT_EQ(b.node.telemetry().fault_word & kFaultDriveFeedback, 0);
  EXPECT_GT(b.drives[1].commands, inside);
  EXPECT_NE(b.drives[0].last_command_m, 0.85f) << "the board rolls";
}

// A latch booted from a valid record, not latched, its record written again (every boot proves
// the store writable) and released from its boot hold.
EstopLatch running_latch(std::uint64_t boot_us = 0) {
  EstopLatch e;
  e.on_boot(boot_us, {.state = SafetyState::kOk, .record = {}});
  e.on_persisted(e.generation(), true, boot_us);
  e.update(boot_us + 10'000, true, false);
  return e;
}

TEST(EstopLatch, LatchesUntilAClearJudgedAfterTheLastFrame) {
  EstopLatch e = running_latch();
  EXPECT_FALSE(e.holds());
  e.on_estop({.stop = false}, 1000);
  EXPECT_FALSE(e.latched());
  EXPECT_FALSE(e.asserted(1000)) << "stop = 0 asserts nothing";
  e.on_estop({.stop = true, .source_node = 10}, 2000);
  EXPECT_TRUE(e.latched());
  EXPECT_EQ(e.source(), 10);
  EXPECT_FALSE(e.persisted()) << "held at once; the store is written after";
  e.on_estop({.stop = true, .source_node = 11}, 3000);
  EXPECT_EQ(e.source(), 10) << "the first source is the one that stopped the board";
  e.on_estop({.stop = false}, 4000);
  EXPECT_TRUE(e.latched()) << "stop = 0 is not a release";
  // Who may clear it (a signed clear faults command) is the CommandServer's to check.
  EXPECT_TRUE(e.clear(e.events()));
  EXPECT_FALSE(e.latched());
  EXPECT_TRUE(e.persisted()) << "the clear wrote the unlatched record";
  EXPECT_EQ(e.source(), kEstopSourceNone);
}

TEST(EstopLatch, AFrameHeardAfterTheClearWasJudgedSurvivesIt) {
  EstopLatch e = running_latch();
  e.on_estop({.stop = true, .source_node = 10}, 2000);
  e.on_persisted(e.generation(), true, 3000);
  const std::uint32_t judged = e.events();
  e.on_estop({.stop = true, .source_node = 12}, 4000);  // while the clear is carried out
  EXPECT_FALSE(e.clear(judged));
  EXPECT_TRUE(e.latched());
  EXPECT_EQ(e.source(), 10);
  EXPECT_FALSE(e.persisted()) << "the clear wrote 'unlatched': the latch is written again";
  EXPECT_TRUE(e.persist_due(4000));
}

TEST(EstopLatch, AssertsForThreeRepeatPeriodsAfterTheLastFrame) {
  static_assert(kEstopRepeatPeriod_us == 100'000u, "the message table's estop period");
  static_assert(kEstopAssertTimeout_us == 300'000u);
  EstopLatch e = running_latch();
  constexpr std::uint64_t t0 = 5'000'000;
  e.on_estop({.stop = true, .source_node = 3}, t0);
  EXPECT_TRUE(e.asserted(t0));
  EXPECT_TRUE(e.asserted(t0 + kEstopAssertTimeout_us)) << "at the bound: still asserting";
  EXPECT_FALSE(e.asserted(t0 + kEstopAssertTimeout_us + 1)) << "past it: ended";
  e.on_estop({.stop = true, .source_node = 3}, t0 + 250'000);
  EXPECT_TRUE(e.asserted(t0 + kEstopAssertTimeout_us + 1)) << "a repeat renews it";
  e.clear(e.events());
  EXPECT_TRUE(e.asserted(t0 + 300'000)) << "a clear does not end a source that repeats";
}

// What the store held at boot, and what the board does with it (ARCHITECTURE, E-stop semantics).
TEST(EstopLatch, BootsFromItsStoredRecord) {
  struct Case {
    PersistedEstop stored;
    bool latched;
    std::uint8_t source;
    bool persisted;
  };
  const Case cases[] = {
      {{SafetyState::kOk, {.latched = false}}, false, kEstopSourceBootHold, false},
      {{SafetyState::kOk, {.latched = true, .source = 42}}, true, 42, false},
      {{SafetyState::kBlank, {}}, false, kEstopSourceBootHold, false},
      {{SafetyState::kStoreUnavailable, {}}, true, kEstopSourceSafetyLost, false},
      {{SafetyState::kRecordMissing, {}}, true, kEstopSourceSafetyLost, false},
      {{SafetyState::kRecordDamaged, {}}, true, kEstopSourceSafetyLost, false},
  };
  for (const Case& c : cases) {
    EstopLatch e;
    e.on_boot(1000, c.stored);
    EXPECT_EQ(e.latched(), c.latched) << to_string(c.stored.state);
    EXPECT_EQ(e.source(), c.source) << to_string(c.stored.state);
    EXPECT_EQ(e.persisted(), c.persisted) << to_string(c.stored.state);
    EXPECT_TRUE(e.holds()) << to_string(c.stored.state);
    e.update(20'000, true, false);
    EXPECT_TRUE(e.holds()) << to_string(c.stored.state) << ": its record is not written yet";
    e.on_persisted(e.generation(), true, 30'000);
    EXPECT_EQ(e.holds(), c.latched) << to_string(c.stored.state);
  }
}

TEST(EstopLatch, ABlankStoreRollsOnlyOnceItsRecordIsWritten) {
  EstopLatch e;
  e.on_boot(0, {.state = SafetyState::kBlank});
  e.update(10'000, true, false);
  EXPECT_TRUE(e.holds());
  ASSERT_TRUE(e.persist_due(10'000));
  EXPECT_EQ(e.record(), (EstopRecord{.latched = false, .source = kEstopSourceNone}));
  e.on_persisted(e.generation(), true, 20'000);
  EXPECT_FALSE(e.holds());
}

TEST(EstopLatch, ARecordTheStoreCannotKeepLatchesAndIsRetriedEverySecond) {
  EstopLatch e;
  e.on_boot(0, {.state = SafetyState::kBlank});
  e.update(10'000, true, false);
  e.on_persisted(e.generation(), false, 20'000);
  EXPECT_TRUE(e.latched());
  EXPECT_EQ(e.source(), kEstopSourceSafetyLost);
  EXPECT_TRUE(e.write_failed());
  EXPECT_FALSE(e.persist_due(20'000 + kSafetyWriteRetry_us));
  EXPECT_TRUE(e.persist_due(20'000 + kSafetyWriteRetry_us + 1));
  EXPECT_EQ(e.record(), (EstopRecord{.latched = true, .source = kEstopSourceSafetyLost}));
  e.on_persisted(e.generation(), true, 30'000 + kSafetyWriteRetry_us);
  EXPECT_TRUE(e.latched()) << "kept: only a signed clear releases";
  EXPECT_FALSE(e.write_failed());
}

TEST(EstopLatch, AWriteOfAnOlderStateDoesNotCountAsPersisted) {
  EstopLatch e = running_latch();
  e.on_estop({.stop = true, .source_node = 7}, 1000);
  const std::uint32_t written = e.generation();
  e.clear(e.events());
  e.on_estop({.stop = true, .source_node = 8}, 2000);  // latched again before the write ended
  e.on_persisted(written, true, 3000);
  EXPECT_FALSE(e.persisted());
  EXPECT_EQ(e.record().source, 8);
}

TEST(EstopLatch, AnUnreadableFrameOfTheClassLatches) {
  EstopLatch e = running_latch();
  e.on_unreadable(1000);
  EXPECT_TRUE(e.latched());
  EXPECT_EQ(e.source(), kEstopSourceUnreadable);
  EXPECT_TRUE(e.asserted(1000)) << "it may have been a repeating source's frame";
}

TEST(EstopLatch, BootHoldEndsInTheFirstCycleThatHearsTheRobotClear) {
  constexpr std::uint64_t boot = 1'000'000;
  EstopLatch e;
  e.on_boot(boot, {.state = SafetyState::kOk});
  e.on_persisted(e.generation(), true, boot);
  EXPECT_TRUE(e.holds());
  EXPECT_TRUE(e.boot_held());
  EXPECT_FALSE(e.latched()) << "not the e-stop bit: six boards booting together must release";
  EXPECT_EQ(e.source(), kEstopSourceBootHold);
  e.update(boot + 10'000, false, false);
  EXPECT_TRUE(e.boot_held()) << "no peer heard yet";
  e.update(boot + 20'000, true, false);
  EXPECT_FALSE(e.holds()) << "first clear cycle";
  EXPECT_EQ(e.source(), kEstopSourceNone);
  e.update(boot + 30'000, true, true);
  EXPECT_FALSE(e.holds()) << "released: a peer's (stale) e-stop bit never holds it again";
}

TEST(EstopLatch, ABootingBoardThatMissedTheStopLatchesOnAPeersEstopBit) {
  constexpr std::uint64_t boot = 1'000'000;
  EstopLatch e;
  e.on_boot(boot, {.state = SafetyState::kOk});
  e.update(boot + 10'000, true, true);
  EXPECT_TRUE(e.latched()) << "the peers are latched: so is it, until a signed clear";
  EXPECT_EQ(e.source(), kEstopSourcePeer);
  EXPECT_FALSE(e.persisted());
  e.update(boot + 20'000, true, false);
  EXPECT_TRUE(e.latched()) << "no status frame, forged or not, releases a latch";
}

TEST(EstopLatch, ALoneBoardListensAWholeAssertTimeout) {
  constexpr std::uint64_t boot = 1'000'000;
  EstopLatch e;
  e.on_boot(boot, {.state = SafetyState::kOk});
  e.update(boot + kEstopAssertTimeout_us - 1, false, false);
  EXPECT_TRUE(e.boot_held());
  e.update(boot + kEstopAssertTimeout_us, false, false);
  EXPECT_FALSE(e.boot_held());
}

TEST(EstopLatch, BootHoldLastsWhileARepeatedFrameIsHeard) {
  constexpr std::uint64_t boot = 1'000'000;
  EstopLatch e;
  e.on_boot(boot, {.state = SafetyState::kOk});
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
  e.on_boot(0, {.state = SafetyState::kOk});
  e.on_persisted(e.generation(), true, 0);
  e.clear(e.events());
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
