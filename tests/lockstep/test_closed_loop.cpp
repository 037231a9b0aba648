// The firmware in closed loop with the virtual robot: state estimation against ground truth,
// agreement between boards on clean and lossy buses, and a board dying mid-run.
#include <gtest/gtest.h>

#include "firmware/strut_node.hpp"
#include "firmware/topology/faces.hpp"
#include "policies/generated_pool.hpp"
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

TEST(ClosedLoop, BoardsAgreeEveryCycleOnACleanBusWhileRolling) {
  RunOptions o = short_run(2, 10.0);
  const RunSummary s = run_closed_loop(o);
  EXPECT_EQ(s.disagreement_cycles, 0u);
  EXPECT_GE(s.state_accuracy, 0.99);
  EXPECT_GE(s.flops, 1) << "the seed pool must make the robot flop";
}

TEST(ClosedLoop, BoardsReagreeWithinBoundedCyclesWhenFivePercentOfFramesDrop) {
  RunOptions o = short_run(2, 10.0);
  o.bus_faults.drop_probability = 0.05;
  const RunSummary s = run_closed_loop(o);
  // A dropped status frame leaves one board with an older word for a cycle; the debouncer
  // (3 samples) and one-cycle latency bound the disagreement.
  EXPECT_LE(s.longest_disagreement_cycles, 5);
  EXPECT_GE(s.state_accuracy, 0.99);
}

TEST(ClosedLoop, KillingOneBoardLeavesTheOthersRunningAndConsistent) {
  RunOptions o = short_run(2, 4.0);
  o.kills = {{.strut = 3, .time_s = 1.0}};
  LockstepRunner runner(o);
  while (!runner.done()) runner.step_cycle();
  EXPECT_FALSE(runner.board_running(3));
  int face = -2;
  for (int s = 0; s < topo::kRods; ++s) {
    if (s == 3) continue;
    const auto& t = runner.node(s).telemetry();
    EXPECT_TRUE(t.unknown_struts & (1u << 3)) << "board " << s << " must see strut 3 missing";
    EXPECT_TRUE(t.fault_word & fw::kFaultStaleContacts);
    if (face == -2) face = t.face.face;
    EXPECT_EQ(t.face.face, face) << "the five survivors must agree";
  }
  const RunSummary s = runner.summary();
  EXPECT_GT(s.cycles, 0u);
}

TEST(ClosedLoop, SameSeedSameTrajectory) {
  const RunSummary a = run_closed_loop(short_run(5, 3.0));
  const RunSummary b = run_closed_loop(short_run(5, 3.0));
  EXPECT_EQ(a.final_x_m, b.final_x_m);
  EXPECT_EQ(a.final_y_m, b.final_y_m);
  EXPECT_EQ(a.max_tension_N, b.max_tension_N);
}

}  // namespace
}  // namespace sb::sim
