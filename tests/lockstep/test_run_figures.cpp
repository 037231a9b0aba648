// The figures both loops report about stops and recoveries, fed synthetic per-board reports.
#include <gtest/gtest.h>

#include <cmath>

#include "sim_hal/lockstep/run_figures.hpp"

namespace sb::sim {
namespace {

using fw::RecoveryKind;

BoardReports boards(int face, RecoveryKind kind = RecoveryKind::kNone, bool gave_up = false) {
  BoardReports b{};
  for (BoardReport& r : b) r = {true, face, kind, gave_up};
  return b;
}

const RecoveryTally& tally(const RecoveryMeter& m, RecoveryKind k) {
  return m.stats()[static_cast<std::size_t>(k)];
}

TEST(RecoveryMeter, OneEpisodeForSixBoardsThatEnterAndLeaveAtDifferentCycles) {
  RecoveryMeter m;
  BoardReports b = boards(-1);
  m.update(b);
  b[2].recovery = RecoveryKind::kFacelessRest;  // the first board enters
  m.update(b);
  for (BoardReport& r : b) r.recovery = RecoveryKind::kFacelessRest;
  m.update(b);
  for (int s = 0; s < 5; ++s) b[static_cast<std::size_t>(s)].recovery = RecoveryKind::kNone;
  m.update(b);  // one board still in it: not over
  EXPECT_EQ(tally(m, RecoveryKind::kFacelessRest).started, 1);
  EXPECT_EQ(tally(m, RecoveryKind::kFacelessRest).succeeded, 0);
  b[5].recovery = RecoveryKind::kNone;
  m.update(b);
  EXPECT_EQ(tally(m, RecoveryKind::kFacelessRest).started, 1);
  EXPECT_EQ(tally(m, RecoveryKind::kFacelessRest).succeeded, 1);
  EXPECT_EQ(tally(m, RecoveryKind::kFacelessRest).gave_up, 0);
  m.update(boards(3, RecoveryKind::kStalledFlop));
  m.update(boards(3));
  EXPECT_EQ(tally(m, RecoveryKind::kStalledFlop).started, 1);
  EXPECT_EQ(tally(m, RecoveryKind::kStalledFlop).succeeded, 1);
  EXPECT_EQ(tally(m, RecoveryKind::kFacelessRest).started, 1);
}

TEST(RecoveryMeter, AGaveUpFromOneBoardMakesTheEpisodeGiveUpOnceAndNotSucceed) {
  RecoveryMeter m;
  BoardReports b = boards(-1, RecoveryKind::kTwoFaceRest);
  m.update(b);
  b[4].recovery_gave_up = true;
  m.update(b);
  EXPECT_TRUE(m.gave_up_now());
  m.update(b);  // still holding and saying so: counted once
  EXPECT_EQ(tally(m, RecoveryKind::kTwoFaceRest).gave_up, 1);
  m.update(boards(7));
  EXPECT_FALSE(m.gave_up_now());
  EXPECT_EQ(tally(m, RecoveryKind::kTwoFaceRest).started, 1);
  EXPECT_EQ(tally(m, RecoveryKind::kTwoFaceRest).succeeded, 0);
  EXPECT_EQ(tally(m, RecoveryKind::kTwoFaceRest).gave_up, 1);
}

TEST(RecoveryMeter, ABoardThatDropsToNoneAsItGivesUpIsChargedToItsKind) {
  RecoveryMeter m;
  m.update(boards(-1, RecoveryKind::kAmbiguousFace));
  m.update(boards(-1, RecoveryKind::kNone, true));
  EXPECT_EQ(tally(m, RecoveryKind::kAmbiguousFace).gave_up, 1);
  EXPECT_EQ(tally(m, RecoveryKind::kAmbiguousFace).succeeded, 0);
}

TEST(RecoveryMeter, DeadBoardsAreNotHeard) {
  RecoveryMeter m;
  BoardReports b = boards(2);
  b[1] = {false, -1, RecoveryKind::kStalledFlop, true};
  m.update(b);
  EXPECT_EQ(tally(m, RecoveryKind::kStalledFlop).started, 0);
  EXPECT_FALSE(m.gave_up_now());
}

TEST(RecoveryKindSignal, ValuesOutsideTheEnumAreNone) {
  EXPECT_EQ(recovery_or_none(4), RecoveryKind::kStalledFlop);
  EXPECT_EQ(recovery_or_none(5), RecoveryKind::kNone);
  EXPECT_EQ(recovery_or_none(7), RecoveryKind::kNone);
}

constexpr double kDt = 0.01;

TEST(StopMeter, UnknownSecondsCountAnyLiveBoardUnknownAndTheRunAtTheEnd) {
  StopMeter m;
  m.start(0.0, {});
  int k = 0;
  for (; k < 100; ++k) m.update((k + 1) * kDt, 3, {}, boards(3));
  BoardReports b = boards(3);
  b[0].face = -1;
  for (; k < 150; ++k) m.update((k + 1) * kDt, 3, {}, b);
  for (; k < 200; ++k) m.update((k + 1) * kDt, 3, {}, boards(3));
  b = boards(3);
  b[4] = {false, -1, RecoveryKind::kNone, false};  // dead: says nothing
  for (; k < 250; ++k) m.update((k + 1) * kDt, 3, {}, b);
  b[1].face = -1;
  for (; k < 300; ++k) m.update((k + 1) * kDt, 3, {}, b);
  const StopStats s = m.stats();
  EXPECT_NEAR(s.unknown_state_s, 1.0, 1e-9);
  EXPECT_NEAR(s.unknown_at_end_s, 0.5, 1e-9);
}

TEST(StopMeter, AFacelessRestNeverEndsTheIntervalAndTheOpenEndCounts) {
  StopMeter m;
  m.start(0.0, {});
  double t = 0.0;
  auto run = [&](int truth, double seconds) {
    for (long k = 0; k < std::lround(seconds / kDt); ++k) {
      t += kDt;
      m.update(t, truth, {}, boards(truth >= 0 ? truth : -1));
    }
  };
  run(5, 2.0);
  run(-1, 0.5);  // mid-flop
  run(6, 3.0);   // the flop landed at 2.5 s
  run(-2, 6.0);  // a faceless rest
  run(6, 1.0);   // back on the same face: no change
  run(7, 1.0);   // a flop at 12.5 s: 10 s since 2.5 s
  StopStats s = m.stats();
  EXPECT_NEAR(s.longest_without_state_change_s, 10.0, 0.015);
  EXPECT_NEAR(s.without_state_change_at_end_s, 1.0, 0.015);
  run(-2, 12.0);
  s = m.stats();
  EXPECT_NEAR(s.without_state_change_at_end_s, 13.0, 0.015);
  EXPECT_NEAR(s.longest_without_state_change_s, 13.0, 0.015);
}

TEST(StopMeter, StillMeansWithinTenCentimetresOfWhereTheIntervalBegan) {
  StopMeter m;
  m.start(0.0, {0.0, 0.0, 0.5});
  double t = 0.0;
  // Creeping 0.5 mm a cycle: 0.1 m after 200 cycles, so intervals of 2 s.
  double x = 0.0;
  for (int k = 0; k < 1000; ++k) {
    t += kDt;
    x += 0.0005;
    m.update(t, 1, {x, 0.0, 0.5}, boards(1));
  }
  EXPECT_NEAR(m.stats().longest_still_s, 2.01, 0.02);
  for (int k = 0; k < 700; ++k) {  // stands at x for 7 s, heaving vertically only
    t += kDt;
    m.update(t, 1, {x, 0.0, 0.5 + 0.1 * (k % 2)}, boards(1));
  }
  EXPECT_GT(m.stats().longest_still_s, 7.0);
  EXPECT_LT(m.stats().longest_still_s, 9.1);
}

RunFigures figures(int reached, int total, StopStats stops) {
  RunFigures f;
  f.targets_reached = reached;
  f.targets_total = total;
  f.stops = stops;
  decide_outcome(f);
  return f;
}

TEST(Outcome, EachCauseAndItsLine) {
  StopStats rolling;
  rolling.longest_without_state_change_s = 3.0;
  rolling.without_state_change_at_end_s = 1.0;
  RunFigures f = figures(2, 2, rolling);
  EXPECT_EQ(outcome_name(f.outcome), "all_targets_reached");
  f = figures(1, 2, rolling);
  EXPECT_EQ(outcome_name(f.outcome), "out_of_time");
  EXPECT_EQ(f.outcome_detail, "reached 1 of 2 targets: out of time (no stop longer than 5 s)");

  StopStats stuck;
  stuck.unknown_at_end_s = 40.2;
  stuck.without_state_change_at_end_s = 44.0;
  stuck.longest_without_state_change_s = 44.0;
  f = figures(1, 2, stuck);
  EXPECT_EQ(outcome_name(f.outcome), "stopped_unknown_state");
  EXPECT_EQ(f.outcome_detail,
            "reached 1 of 2 targets: stopped in an unknown state for the last 40.2 s");

  StopStats stalled;
  stalled.without_state_change_at_end_s = 5.5;
  stalled.longest_without_state_change_s = 5.5;
  f = figures(0, 1, stalled);
  EXPECT_EQ(outcome_name(f.outcome), "stalled");
  stalled.without_state_change_at_end_s = 4.9;  // the bound's other side
  f = figures(0, 1, stalled);
  EXPECT_EQ(outcome_name(f.outcome), "out_of_time");
  EXPECT_NE(f.outcome_detail.find("after a stop of 5.5 s"), std::string::npos) << f.outcome_detail;

  f.stops = stuck;
  f.gave_up_at_end = true;
  f.recoveries[static_cast<std::size_t>(RecoveryKind::kFacelessRest)].gave_up = 1;
  decide_outcome(f);
  EXPECT_EQ(outcome_name(f.outcome), "recovery_gave_up");
  EXPECT_NE(f.outcome_detail.find("faceless_rest"), std::string::npos) << f.outcome_detail;
}

TEST(FiguresMeter, CountsTargetsAndRecoveriesTogether) {
  FiguresMeter m;
  m.start(0.0, {});
  m.update(0.01, 2, {}, boards(2, RecoveryKind::kStalledFlop));
  m.update(0.02, 2, {}, boards(2));
  const RunFigures f = m.figures(1, 3);
  EXPECT_EQ(f.targets_total, 3);
  EXPECT_EQ(f.recoveries[static_cast<std::size_t>(RecoveryKind::kStalledFlop)].succeeded, 1);
  EXPECT_EQ(outcome_name(f.outcome), "out_of_time");

  m.start(1.0, {});  // armed again: nothing from before counts
  m.update(1.01, 2, {}, boards(2));
  EXPECT_EQ(
      m.figures(0, 1).recoveries[static_cast<std::size_t>(RecoveryKind::kStalledFlop)].started, 0);
}

}  // namespace
}  // namespace sb::sim
