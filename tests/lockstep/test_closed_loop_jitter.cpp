// The lockstep runner with HIL's timing in a seeded form (per-board phases, frames a cycle late):
// deterministic, really changing when frames arrive, and the closed loop still rolling with it.
#include <gtest/gtest.h>

#include <cstdio>

#include "policies/generated_pool.hpp"
#include "sim_hal/lockstep/lockstep_runner.hpp"

namespace sb::sim {
namespace {

RunOptions jittered_run(int face, double duration_s, std::uint64_t seed) {
  RunOptions o;
  o.sim.start.face_down = face;
  o.pool = policies::kBuiltinPool;
  o.duration_s = duration_s;
  o.settle_s = 1.5;
  o.seed = seed;
  apply_jitter(o);
  return o;
}

TEST(ClosedLoopJitter, SameSeedSameSummary) {
  const RunSummary a = run_closed_loop(jittered_run(5, 3.0, 11));
  const RunSummary b = run_closed_loop(jittered_run(5, 3.0, 11));
  EXPECT_EQ(a.final_x_m, b.final_x_m);
  EXPECT_EQ(a.final_y_m, b.final_y_m);
  EXPECT_EQ(a.max_tension_N, b.max_tension_N);
  EXPECT_EQ(a.disagreement_cycles, b.disagreement_cycles);
  EXPECT_EQ(a.figures.stops.unknown_state_s, b.figures.stops.unknown_state_s);
  EXPECT_EQ(a.figures.outcome_detail, b.figures.outcome_detail);
}

struct Timing {
  std::uint64_t at_send = 0;
  std::uint64_t late = 0;
  std::uint64_t sent = 0;
};

Timing frame_timing(const RunOptions& o) {
  LockstepRunner r(o);
  while (!r.done()) r.step_cycle();
  const BusStats& b = r.bus().stats();
  return {b.frames_delivered_at_send, b.frames_late, b.frames_sent};
}

TEST(ClosedLoopJitter, FramesReachLaterPhasesInTheCycleAndSomeArriveLate) {
  RunOptions plain = jittered_run(2, 1.0, 3);
  plain.jitter = {};
  plain.bus_faults = {};
  const Timing lockstep = frame_timing(plain);
  EXPECT_EQ(lockstep.at_send, 0u) << "lockstep: every frame a cycle later";
  EXPECT_EQ(lockstep.late, 0u);

  const Timing jitter = frame_timing(jittered_run(2, 1.0, 3));
  EXPECT_GT(jitter.at_send, jitter.sent / 2) << "most frames are on the wire as they are sent";
  const double late_share = static_cast<double>(jitter.late) / static_cast<double>(jitter.sent);
  EXPECT_NEAR(late_share, kJitterLateShare, 0.005);
}

TEST(ClosedLoopJitter, PhasesChangeWhatTheBoardsSee) {
  // Same seed, same physics: only the timing differs. In lockstep all six evaluate the same word in
  // the same cycle; at their own phases a board stepped later sees a contact change a cycle before
  // one stepped earlier, as in HIL.
  RunOptions plain = jittered_run(2, 10.0, 5);
  plain.jitter = {};
  plain.bus_faults = {};
  RunOptions phases = plain;
  phases.jitter.board_phases = true;
  const RunSummary a = run_closed_loop(plain);
  const RunSummary b = run_closed_loop(phases);
  EXPECT_EQ(a.disagreement_cycles, 0u);
  EXPECT_GT(b.disagreement_cycles, 0u);
}

TEST(ClosedLoopJitter, StillRollsAndTheBoardsAgree) {
  const RunSummary s = run_closed_loop(jittered_run(2, 20.0, 7));
  std::printf("[jitter] %d flops, %.2f m, accuracy %.4f, disagreement %llu cycles (longest %d)\n",
              s.flops, s.progress_toward_goal_m, s.state_accuracy,
              static_cast<unsigned long long>(s.disagreement_cycles),
              s.longest_disagreement_cycles);
  EXPECT_GE(s.flops, 3);
  EXPECT_GT(s.progress_toward_goal_m, 1.0);
  EXPECT_GE(s.state_accuracy, 0.99) << "at rest on a face the boards name it";
  // Mid-flop, pivoting on two endcaps, boards whose words changed a cycle apart can hold
  // different estimates (some keep the old face, some go unknown). Before boards that name no
  // face took the lowest-numbered board's named face, such a split lasted until the new face
  // landed: up to 173 cycles with this pool (seed 7). Now a few cycles.
  EXPECT_LE(s.longest_disagreement_cycles, 10) << "boards re-agree within 0.1 s";
  EXPECT_EQ(s.figures.targets_total, 1);
  EXPECT_EQ(s.figures.outcome, Outcome::kOutOfTime) << s.figures.outcome_detail;
}

}  // namespace
}  // namespace sb::sim
