// The situations that held the robot for ever, recreated in closed loop, each ending with the
// robot rolling again, and each shown to stop with the recoveries off (so every test can fail):
// a faceless rest, a rest on two faces, the 0.3 m/s pool's stalled flop, and a dead strut with the
// robot on one of the two mirror faces its silence makes look alike.
//
// The rests start from a start face and 24 held rest lengths that rest_shape_search found; the
// precondition (the settled contact word) is checked first, so a physics change that moves the
// pose fails here loudly rather than testing something else.
#include <gtest/gtest.h>

#include <array>
#include <bit>
#include <string>

#include "firmware/state/contact_assembler.hpp"
#include "firmware/state/face_rule.hpp"
#include "firmware/topology/faces.hpp"
#include "policies/generated_pool.hpp"
#include "policies/pool_file.hpp"
#include "sim_hal/lockstep/lockstep_runner.hpp"
#include "sim_hal/virtual_robot.hpp"
#include "tests/sim/ideal_sensors.hpp"

namespace sb::sim {
namespace {

struct RestStart {
  std::uint16_t contacts = 0;  // the word the robot must settle on
  int face = 0;
  std::array<double, topo::kCables> rest_lengths_m{};
};

// These situations were recorded before the endcap sensors had noise, flips, dropout and
// latency; they are recreated in the model they were recorded in (a light contact of the
// two-face rest flickers under 1 N of noise).
SimConfig recorded_model() {
  return test::ideal_sensors();
}

RunOptions base_options(double duration_s) {
  RunOptions o;
  o.sim = recorded_model();
  o.pool = policies::kBuiltinPool;
  o.duration_s = duration_s;
  o.targets = {{40.0, 25.0}};
  o.seed = 5;
  return o;
}

// Runs `o` from the held shape; returns the summary, or fails when the shape does not settle on
// the recorded contact word.
RunSummary run_from_rest(RunOptions o, const RestStart& start) {
  o.sim.start.face_down = start.face;
  LockstepRunner runner(o);
  VirtualRobot& robot = runner.robot();
  for (int c = 0; c < topo::kCables; ++c) robot.command_rest_length(c, start.rest_lengths_m[c]);
  EXPECT_TRUE(robot.settle(10.0));
  EXPECT_EQ(robot.contact_bits(), start.contacts) << "the recorded start state no longer rests "
                                                     "there: find another with rest_shape_search";
  while (!runner.done()) runner.step_cycle();
  return runner.summary();
}

RunOptions without_recoveries(RunOptions o) {
  o.firmware.recovery.enabled = false;
  return o;
}

const RecoveryTally& stat(const RunSummary& s, fw::RecoveryKind k) {
  return s.figures.recoveries[static_cast<std::size_t>(k)];
}

// No stop longer than this in a run that recovers (the bound for the sweeps).
constexpr double kLongestStop_s = 5.0;

void expect_rolling_again(const RunSummary& s, const char* what,
                          double longest_stop_s = kLongestStop_s) {
  EXPECT_GE(s.flops, 10) << what;
  EXPECT_GT(s.progress_toward_goal_m, 3.0) << what;
  EXPECT_LT(s.figures.stops.longest_without_state_change_s, longest_stop_s) << what;
  EXPECT_NE(s.figures.outcome, Outcome::kStoppedUnknownState) << what;
  EXPECT_NE(s.figures.outcome, Outcome::kStalled) << what;
}

void expect_stopped(const RunSummary& s, const char* what) {
  EXPECT_LE(s.flops, 1) << what;
  EXPECT_GT(s.figures.stops.longest_without_state_change_s, 15.0) << what;
}

// Endcaps 3, 4 and 8: three contacts that are no face, the rest the HIL demo (seed 1) held on.
const RestStart kFacelessRest{0x118, 15, {0.813, 0.901, 0.630, 1.078, 0.797, 0.661, 1.038, 1.021,
                                          1.076, 0.936, 0.764, 0.654, 0.611, 0.692, 0.944, 0.938,
                                          0.893, 0.976, 0.639, 0.782, 0.724, 0.829, 0.935, 0.685}};
// Endcaps 3, 5, 8 and 10: faces 14 and 15 at once, the rest HIL seed 2 held on.
const RestStart kTwoFaceRest{0x528, 15, {0.679, 0.636, 1.057, 0.936, 1.064, 0.782, 0.669, 1.064,
                                         0.652, 1.064, 0.785, 1.022, 0.781, 0.760, 0.966, 0.689,
                                         0.714, 0.909, 1.071, 1.088, 1.077, 1.012, 0.772, 0.833}};

TEST(ClosedLoopRecovery, StartStatesAreTheRestsTheyAreNamedFor) {
  EXPECT_EQ(fw::faces_fitting(kFacelessRest.contacts, fw::kAllNodesMask), 0u);
  EXPECT_GE(std::popcount(static_cast<unsigned>(kFacelessRest.contacts)), 3);
  EXPECT_EQ(std::popcount(fw::faces_fitting(kTwoFaceRest.contacts, fw::kAllNodesMask)), 2);
}

TEST(ClosedLoopRecovery, FacelessRestGoesNeutralLandsOnAFaceAndRollsOn) {
  const RunSummary off = run_from_rest(without_recoveries(base_options(30.0)), kFacelessRest);
  expect_stopped(off, "recoveries off");
  const RunSummary on = run_from_rest(base_options(30.0), kFacelessRest);
  expect_rolling_again(on, "recoveries on");
  EXPECT_GE(stat(on, fw::RecoveryKind::kFacelessRest).succeeded, 1);
  EXPECT_EQ(stat(on, fw::RecoveryKind::kFacelessRest).gave_up, 0);
}

TEST(ClosedLoopRecovery, TwoFaceRestTakesAFaceByTheSharedRuleAndRollsOn) {
  const RunSummary off = run_from_rest(without_recoveries(base_options(30.0)), kTwoFaceRest);
  expect_stopped(off, "recoveries off");
  const RunSummary on = run_from_rest(base_options(30.0), kTwoFaceRest);
  expect_rolling_again(on, "recoveries on");
  EXPECT_GE(stat(on, fw::RecoveryKind::kTwoFaceRest).succeeded, 1);
  EXPECT_EQ(on.disagreement_cycles, 0u) << "every board takes the same face";
}
}  // namespace
}  // namespace sb::sim

namespace sb::sim {
namespace {

// Face 5 toward (-61, -100) with the 0.3 m/s pool of before the recoveries (kept as test data,
// the committed pool is retrained): the motors stall and the flop never completes (1 flop in 60 s
// before the stalled-flop recovery).
RunOptions stalled_flop_case() {
  RunOptions o;
  o.sim = recorded_model();
  o.pool = policies::load_pool_file(SB_TEST_DATA_DIR "/stalling_0.3mps_pool.json");
  o.sim.motor.speed_mps = 0.3;
  o.sim.start.face_down = 5;
  o.targets = {{-61.0, -100.0}};
  o.seed = 31;
  o.duration_s = 60.0;
  return o;
}

TEST(ClosedLoopRecovery, StalledFlopOfTheFastPoolRollsOnWithTheRecovery) {
  const RunSummary off = run_closed_loop(without_recoveries(stalled_flop_case()));
  expect_stopped(off, "recoveries off");
  const RunSummary on = run_closed_loop(stalled_flop_case());
  expect_rolling_again(on, "recoveries on");
  int recoveries = 0;
  for (const RecoveryTally& t : on.figures.recoveries) recoveries += t.succeeded;
  EXPECT_GE(recoveries, 1);
}

// The two faces a silent strut's bits cannot tell apart, with the robot on the first of them.
struct MirrorStart {
  int strut = -1;
  int face = -1;
};

MirrorStart mirror_start(int strut) {
  const unsigned known = fw::kAllNodesMask & ~(3u << (2 * strut));
  for (int f = 0; f < topo::kFaces; ++f) {
    if (std::popcount(fw::faces_fitting(topo::face_node_mask(f) & known, known)) == 2) {
      return {strut, f};
    }
  }
  return {};
}

TEST(ClosedLoopRecovery, DeadStrutOnAMirrorFaceGuessesAndRollsOn) {
  for (const int strut : {0, 3}) {
    const MirrorStart m = mirror_start(strut);
    ASSERT_GE(m.face, 0);
    SCOPED_TRACE("strut " + std::to_string(strut) + " dead on face " + std::to_string(m.face));
    RunOptions o = base_options(40.0);
    o.sim = SimConfig{};  // no recorded pose: the default model, noisy sensors and all
    // Rocking between two faces, not stopping, is what a dead strut's held muscles do toward
    // some goals (docs/RESULTS.md); this one is rolled toward in every case.
    o.targets = {{100.0, 0.0}};
    o.sim.start.face_down = m.face;
    o.kills = {BoardKill{m.strut, 0.0, -1.0}};
    const RunSummary off = run_closed_loop(without_recoveries(o));
    expect_stopped(off, "recoveries off");
    const RunSummary on = run_closed_loop(o);
    // A dead strut's held muscles leave the robot rocking on four endcaps now and then (strut 3:
    // 6.6 s once), which is not the recovery's to end: it has a face each time.
    expect_rolling_again(on, "recoveries on", 2 * kLongestStop_s);
    EXPECT_GE(stat(on, fw::RecoveryKind::kAmbiguousFace).succeeded, 1) << "strut " << strut;
  }
}

}  // namespace
}  // namespace sb::sim
