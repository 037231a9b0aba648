// The firmware in closed loop with the virtual robot: state estimation against ground truth,
// agreement between boards on clean and lossy buses, and a board dying mid-run.
#include <gtest/gtest.h>

#include <cstdio>

#include "firmware/pooling/flop_states.hpp"
#include "firmware/strut_node.hpp"
#include "firmware/topology/faces.hpp"
#include "policies/generated_pool.hpp"
#include "policies/pool_file.hpp"
#include "sim_hal/lockstep/lockstep_runner.hpp"
#include "sim_hal/virtual_robot.hpp"

namespace sb::sim {
namespace {

RunOptions short_run(int face, double duration_s) {
  RunOptions o;
  o.sim.start.face_down = face;
  o.pool = policies::kBuiltinPool;
  o.duration_s = duration_s;
  o.settle_s = 1.5;
  o.seed = 7;
  return o;
}

TEST(ClosedLoop, EveryBoardKnowsTheStartFaceFromEveryFace) {
  for (int face = 0; face < topo::kFaces; ++face) {
    RunOptions o = short_run(face, 1.0);
    o.targets = {{0.0, 0.0}};  // on the target: the navigator says stop, boards hold
    const RunSummary s = run_closed_loop(o);
    EXPECT_GT(s.rest_cycles, 10u) << "face " << face;
    EXPECT_GE(s.state_accuracy, 0.99) << "face " << face;
    EXPECT_EQ(s.disagreement_cycles, 0u) << "face " << face;
  }
}

// The hand-written seed pool (policies/pools/seed_handwritten.json) is what shows the loop working
// before evolution: it must flop the robot from a closed and from an open face.
TEST(ClosedLoop, HandWrittenSeedPoolFlopsFromAClosedAndAnOpenFace) {
  const fw::Pool seed = policies::load_pool_file(SB_SEED_POOL_FILE);
  for (topo::FaceKind kind : {topo::FaceKind::kClosed, topo::FaceKind::kOpen}) {
    const int face = pool::first_face_of_kind(kind);
    RunOptions o = short_run(face, 20.0);
    o.pool = seed;
    const RunSummary s = run_closed_loop(o);
    EXPECT_GE(s.flops, 1) << "start face " << face;
    EXPECT_GE(s.state_accuracy, 0.99) << "start face " << face;
  }
}

TEST(ClosedLoop, BoardsAgreeEveryCycleOnACleanBusWhileRolling) {
  RunOptions o = short_run(2, 10.0);
  const RunSummary s = run_closed_loop(o);
  EXPECT_EQ(s.disagreement_cycles, 0u);
  EXPECT_GE(s.state_accuracy, 0.99);
  EXPECT_GE(s.flops, 1) << "the seed pool must make the robot flop";
}

// The same while rolling: from every start face, toward a goal off to one side, the evolved pool
// flops and every board names each face it comes to rest on. 15 s, so that every run rests on
// faces long enough to judge (with the noisy sensors, 10 s from face 0 rested 29 cycles).
TEST(ClosedLoop, StateIsRightWhileRollingFromEveryStartFace) {
  int total_flops = 0;
  for (int face = 0; face < topo::kFaces; ++face) {
    RunOptions o = short_run(face, 15.0);
    o.targets = {{30.0, 10.0}};
    o.seed = 11 + static_cast<std::uint64_t>(face);
    const RunSummary s = run_closed_loop(o);
    EXPECT_GT(s.rest_cycles, 50u) << "face " << face;
    EXPECT_GE(s.state_accuracy, 0.99) << "face " << face;
    EXPECT_EQ(s.disagreement_cycles, 0u) << "face " << face;
    total_flops += s.flops;
  }
  EXPECT_GE(total_flops, 5 * topo::kFaces) << "the runs must actually roll";
}

TEST(ClosedLoop, BoardsReagreeWithinBoundedCyclesWhenFivePercentOfFramesDrop) {
  RunOptions o = short_run(2, 10.0);
  o.bus_faults.drop_probability = 0.05;
  const RunSummary s = run_closed_loop(o);
  // A dropped status frame leaves one board with an older word for a cycle, and the debouncer
  // (3 samples) then lags it; where the contacts leave a choice the boards follow the
  // lowest-numbered one, so the words agreeing again brings the faces together. Measured over
  // seeds 1-10 of this run: at most 5 cycles (it was 73 before the boards followed a leader).
  std::printf("[drop 5%%] longest disagreement %d cycles, %llu cycles in all\n",
              s.longest_disagreement_cycles,
              static_cast<unsigned long long>(s.disagreement_cycles));
  EXPECT_LE(s.longest_disagreement_cycles, 10);
  EXPECT_GE(s.state_accuracy, 0.99);
}

// What one run does after a time: progress toward the goal and flops from then to the end, and
// the share of cycles from then in which every running board may roll.
struct After {
  double progress_m = 0.0;
  int flops = 0;
  std::uint64_t cycles = 0;
  std::uint64_t rolling_cycles = 0;  // no survivor held by an inhibiting fault
};

// Strut 3 dies 1 s in. The five survivors see its bits go stale, keep naming the face from the
// known bits (the state is right on every rest cycle) and keep rolling: from 2 s to the end,
// summed over eight start faces, they cover at least 30 % of what the full robot covers over the
// same spans of the same seeded runs (6 s: the pool retrained with rods colliding flops about
// once a second here). One start face alone says little: with four cables frozen a run's
// progress swings with every small change of a flop (seed 7 from face 2: survivors 3.8 m and the
// full robot 2.6 m when a hold set the commands to the measured lengths; 0.6 m and 3.2 m since a
// hold steps back to them, target_guard.hpp; over the eight faces 49 % then, 36 % now). The share
// of cycles the survivors may roll is taken over the eight runs too.
// (With four cables frozen the robot can come to rest on one of the two faces the known bits
// cannot tell apart; the ambiguous-face recovery takes it on from there,
// test_closed_loop_recovery.)
TEST(ClosedLoop, KillingOneBoardLeavesTheOthersRunningAndConsistent) {
  constexpr double kKill_s = 1.0;
  constexpr double kFrom_s = 2.0;
  constexpr double kDuration_s = 8.0;
  const auto run_after = [](LockstepRunner& runner) {
    while (runner.control_time_s() < kFrom_s) runner.step_cycle();
    const RunSummary at = runner.summary();
    std::uint64_t cycles = 0;
    std::uint64_t rolling = 0;
    while (!runner.done()) {
      runner.step_cycle();
      ++cycles;
      bool all = true;
      for (int s = 0; s < topo::kRods; ++s) {
        if (runner.board_running(s) && !fw::may_roll(runner.node(s).telemetry().fault_word))
          all = false;
      }
      rolling += all ? 1 : 0;
    }
    const RunSummary end = runner.summary();
    return After{end.progress_toward_goal_m - at.progress_toward_goal_m, end.flops - at.flops,
                 cycles, rolling};
  };
  double full_sum_m = 0.0;
  double survivors_sum_m = 0.0;
  std::uint64_t survivors_cycles = 0;
  std::uint64_t survivors_rolling = 0;
  for (int face : {0, 3, 6, 9, 12, 15, 18}) {
    LockstepRunner reference(short_run(face, kDuration_s));
    full_sum_m += run_after(reference).progress_m;
    RunOptions o = short_run(face, kDuration_s);
    o.kills = {{.strut = 3, .time_s = kKill_s}};
    LockstepRunner runner(o);
    const After a = run_after(runner);
    survivors_sum_m += a.progress_m;
    survivors_cycles += a.cycles;
    survivors_rolling += a.rolling_cycles;
  }
  LockstepRunner reference(short_run(2, kDuration_s));
  const After full = run_after(reference);
  ASSERT_GT(full.progress_m, 0.5) << "the reference run must roll";
  full_sum_m += full.progress_m;

  RunOptions o = short_run(2, kDuration_s);
  o.kills = {{.strut = 3, .time_s = kKill_s}};
  LockstepRunner runner(o);
  const After survivors = run_after(runner);
  survivors_sum_m += survivors.progress_m;
  survivors_cycles += survivors.cycles;
  survivors_rolling += survivors.rolling_cycles;
  EXPECT_FALSE(runner.board_running(3));
  int face = -2;
  for (int s = 0; s < topo::kRods; ++s) {
    if (s == 3) continue;
    const auto& t = runner.node(s).telemetry();
    EXPECT_TRUE(t.unknown_struts & (1u << 3)) << "board " << s << " must see strut 3 missing";
    EXPECT_TRUE(t.fault_word & fw::kFaultStaleContacts) << "and say so";
    if (face == -2) face = t.face.face;
    EXPECT_EQ(t.face.face, face) << "the five survivors must agree";
  }
  const RunSummary s = runner.summary();
  EXPECT_EQ(s.disagreement_cycles, 0u);
  EXPECT_GE(s.state_accuracy, 0.99);
  EXPECT_GT(s.rest_cycles, 30u);
  EXPECT_GE(survivors_sum_m, 0.3 * full_sum_m)
      << "over eight start faces: full robot " << full_sum_m << " m, survivors " << survivors_sum_m
      << " m";
  EXPECT_GE(survivors.flops, 3);
  // Over the eight runs, as the progress: one run's share swings with when a tumble comes. A
  // held board would make it 0; what is not rolling is unknown time, more of it with four
  // cables frozen (0.80 with the 1 s unknown bound, 0.77 with 0.5 s).
  EXPECT_GE(static_cast<double>(survivors_rolling) / static_cast<double>(survivors_cycles), 0.7)
      << "the stale bit alone does not hold the muscles";
}

TEST(ClosedLoop, SameSeedSameTrajectory) {
  const RunSummary a = run_closed_loop(short_run(5, 3.0));
  const RunSummary b = run_closed_loop(short_run(5, 3.0));
  EXPECT_EQ(a.final_x_m, b.final_x_m);
  EXPECT_EQ(a.final_y_m, b.final_y_m);
  EXPECT_EQ(a.max_tension_N, b.max_tension_N);
}

// The default pool of before rod-rod contact (kept as test data) rolled partly by passing rods
// through each other: from face 3 toward (37, -81) two rods' axes met. With the contact the rods
// touch but do not cross, for it and for the committed default pool; without it that old pool
// crosses them, so the figure can show the failure. Touching rods sink a fraction of a millimetre
// into each other before the contact solver parts them (sweeps: at most 0.2 mm), so 1 mm is the
// bound.
constexpr double kRestingOverlap_m = 0.001;

TEST(ClosedLoop, RodsTouchButNeverPassThroughEachOtherWhileRolling) {
  RunOptions o = short_run(3, 30.0);
  o.targets = {{37.0, -81.0}};
  o.seed = 9;
  const RunSummary now = run_closed_loop(o);
  EXPECT_GT(now.flops, 5);
  EXPECT_GT(now.min_rod_clearance_m, -kRestingOverlap_m) << "rods interpenetrate";
  o.pool = policies::load_pool_file(SB_TEST_DATA_DIR "/rod_crossing_default_pool.json");
  const RunSummary old_pool = run_closed_loop(o);
  EXPECT_GT(old_pool.min_rod_clearance_m, -kRestingOverlap_m) << "rods interpenetrate";
  o.sim.contact.rod_rod = false;
  const RunSummary without = run_closed_loop(o);
  EXPECT_LT(without.min_rod_clearance_m, -kRestingOverlap_m)
      << "without contact the rods cross (control)";
}

}  // namespace
}  // namespace sb::sim
