// Proves the recoveries through one StrutNode on fakes, where they meet the face estimator, the
// safety guard and the status frame: a faceless rest moves the board's muscles to the neutral
// shape after its bound (and not before, nor with the recovery off or the e-stop latched), a
// two-face rest and a silent strut's mirror faces are named by the shared rule, a stalled flop
// releases and takes the next edge; the status frame says which recovery runs.
#include <gtest/gtest.h>

#include <bit>

#include "firmware/control/flop_edge.hpp"
#include "tests/unit/last_status.hpp"
#include "tests/unit/strut_bench.hpp"

namespace sb::fw::test {
namespace {

constexpr unsigned kFaceless348 = (1u << 3) | (1u << 4) | (1u << 8);
const RecoveryConfig kRecovery{};
constexpr int kCyclesPerSecond = 100;

// Cycles until the board runs `kind`, at most `limit`; returns the cycles taken.
int cycles_until(StrutBench& b, RecoveryKind kind, int limit) {
  for (int i = 1; i <= limit; ++i) {
    b.cycle();
    if (b.node.telemetry().recovery == kind) return i;
  }
  return limit + 1;
}

int unknown_bound_cycles() {
  return static_cast<int>(kRecovery.unknown_rest_timeout_us / 10'000);
}

TEST(StrutNodeRecovery, FacelessRestGoesToTheNeutralShapeAfterItsBoundAndSaysSo) {
  StrutBench b(1);  // owns endcaps 2 and 3
  ASSERT_TRUE(b.node.init());
  b.set_goal({1.0f, 0.0f, 0.0f});
  b.set_contacts(kFaceless348);
  const int n = cycles_until(b, RecoveryKind::kFacelessRest, 3 * kCyclesPerSecond);
  // The debounce delays the first unknown by a few cycles; the bound itself is a second.
  EXPECT_GT(n, unknown_bound_cycles());
  EXPECT_LE(n, unknown_bound_cycles() + 5);
  b.cycle(150);
  for (int k = 0; k < 4; ++k) {
    EXPECT_FLOAT_EQ(b.commanded()[k], kRecovery.neutral_rest_length_m) << "muscle " << k;
  }
  const proto::StrutStatusMsg s = last_status(b);
  EXPECT_EQ(s.recovery, static_cast<std::uint8_t>(RecoveryKind::kFacelessRest));
  EXPECT_FALSE(s.recovery_gave_up);
  EXPECT_NE(s.fault_word & kFaultUnknownState, 0) << "still the truth: no face";
  EXPECT_EQ(s.face, proto::kUnknown8);
}

TEST(StrutNodeRecovery, FacelessRestHoldsWithTheRecoveryOffOrTheEstopLatched) {
  FirmwareConfig off;
  off.recovery.enabled = false;
  StrutBench b(1, make_pool(7, ramp_targets(0.62f, 0.009f)), off);
  ASSERT_TRUE(b.node.init());
  b.set_goal({1.0f, 0.0f, 0.0f});
  b.set_contacts(kFaceless348);
  b.cycle(20);
  const std::array<float, 4> held = b.commanded();
  b.cycle(5 * kCyclesPerSecond);
  EXPECT_EQ(b.commanded(), held);
  EXPECT_EQ(b.node.telemetry().recovery, RecoveryKind::kNone);

  StrutBench e(1);
  ASSERT_TRUE(e.node.init());
  e.set_goal({1.0f, 0.0f, 0.0f});
  e.set_contacts(kFaceless348);
  e.push_msg(proto::EstopMsg{.stop = true, .sequence = 1, .source_node = 10});
  e.cycle(20);
  const std::array<float, 4> e_held = e.commanded();
  e.cycle(5 * kCyclesPerSecond);
  EXPECT_EQ(e.commanded(), e_held);
  EXPECT_EQ(e.node.telemetry().recovery, RecoveryKind::kNone);
}

TEST(StrutNodeRecovery, TwoFaceRestIsNamedByTheSharedRuleAndRolledFrom) {
  const unsigned rest = (1u << 3) | (1u << 5) | (1u << 8) | (1u << 10);
  const std::uint32_t both = faces_fitting(rest, kAllNodesMask);
  ASSERT_EQ(std::popcount(both), 2);
  std::array<int, topo::kRods> named{};
  for (int strut = 0; strut < topo::kRods; ++strut) {
    StrutBench b(strut);
    ASSERT_TRUE(b.node.init());
    b.set_goal({0.2f, -1.0f, 0.1f});
    b.set_contacts(rest);
    const int n = cycles_until(b, RecoveryKind::kTwoFaceRest, 3 * kCyclesPerSecond);
    EXPECT_LE(n, unknown_bound_cycles() + 5);
    const StrutTelemetry& t = b.node.telemetry();
    ASSERT_TRUE(t.face.known());
    EXPECT_NE(both & (1u << t.face.face), 0u);
    EXPECT_NE(t.flop_state, kNoFlopState);
    EXPECT_EQ(t.fault_word & kInhibitingFaults, 0);
    named[strut] = t.face.face;
    b.cycle();
    EXPECT_EQ(last_status(b).recovery, static_cast<std::uint8_t>(RecoveryKind::kTwoFaceRest));
  }
  for (int strut = 1; strut < topo::kRods; ++strut) {
    EXPECT_EQ(named[strut], named[0]) << "every board takes the same face from the same word";
  }
}

TEST(StrutNodeRecovery, SilentStrutMirrorFacesGetAGuessTheContactsAllow) {
  int pairs_seen = 0;
  for (int silent = 0; silent < topo::kRods; ++silent) {
    const unsigned known = kAllNodesMask & ~(3u << (2 * silent));
    for (int f = 0; f < topo::kFaces; ++f) {
      const unsigned contacts = topo::face_node_mask(f) & known;
      const std::uint32_t fitting = faces_fitting(contacts, known);
      if (std::popcount(fitting) != 2) continue;
      ++pairs_seen;
      const int board = (silent + 1) % topo::kRods;
      StrutBench b(board);
      ASSERT_TRUE(b.node.init());
      b.silence(silent);
      b.set_goal({1.0f, 0.5f, 0.0f});
      b.set_contacts(topo::face_node_mask(f));
      // The board starts on no face: the mirror pair is what it first sees.
      const int n = cycles_until(b, RecoveryKind::kAmbiguousFace, 4 * kCyclesPerSecond);
      ASSERT_LE(n, 4 * kCyclesPerSecond) << "silent " << silent << " face " << f;
      const StrutTelemetry& t = b.node.telemetry();
      ASSERT_TRUE(t.face.known());
      EXPECT_NE(fitting & (1u << t.face.face), 0u);
      EXPECT_NE(t.flop_state, kNoFlopState);
    }
  }
  EXPECT_EQ(pairs_seen, 2 * topo::kRods) << "each silent strut hides two faces' apexes";
}

TEST(StrutNodeRecovery, StalledFlopReleasesToNeutralThenTakesTheNextEdge) {
  const int face = 0;
  const Vec3f goal = to_vec3f(topo::kFaceList[face].edge_outward_x6(0));
  StrutBench b(2);
  ASSERT_TRUE(b.node.init());
  b.set_goal(goal);
  b.set_contacts(topo::face_node_mask(face));
  b.cycle(5);
  const int best = b.node.telemetry().flop_state;
  ASSERT_EQ(best, choose_flop_state(face, goal, 0));
  // The muscles slew to the pool's targets, then stand: from then on the settled time counts.
  int moving = 0;
  while (!b.node.telemetry().drives_settled && moving < 300) {
    b.cycle();
    ++moving;
  }
  ASSERT_LT(moving, 300);
  EXPECT_TRUE(last_status(b).drives_settled);
  const int flop_cycles = static_cast<int>(kRecovery.flop_timeout_us / 10'000);
  b.cycle(flop_cycles - 5);
  EXPECT_EQ(b.node.telemetry().recovery, RecoveryKind::kNone);
  const int n = cycles_until(b, RecoveryKind::kStalledFlop, 10);
  EXPECT_LE(n, 10);
  b.cycle(static_cast<int>(kRecovery.release_us / 10'000) - 5);
  for (int k = 0; k < 4; ++k) EXPECT_FLOAT_EQ(b.commanded()[k], kRecovery.neutral_rest_length_m);
  EXPECT_EQ(b.node.telemetry().flop_state, kNoFlopState);
  EXPECT_EQ(b.node.telemetry().fault_word & kInhibitingFaults, 0);
  b.cycle(10);
  EXPECT_EQ(b.node.telemetry().flop_state, choose_flop_state(face, goal, 1));
  EXPECT_EQ(b.node.telemetry().recovery_attempt, 1);
  EXPECT_EQ(last_status(b).recovery, static_cast<std::uint8_t>(RecoveryKind::kStalledFlop));
}

// A board restarted in the middle of a stalled-flop recovery (fresh timers, so it would roll the
// best edge) joins the attempt the others roll, from their status frames, in the first cycle it
// hears them; with only one board on that attempt against its own four, it keeps its own.
TEST(StrutNodeRecovery, ARestartedBoardJoinsTheStalledFlopAttemptTheOthersRoll) {
  const int face = 0;
  const Vec3f goal = to_vec3f(topo::kFaceList[face].edge_outward_x6(0));
  const int attempt1 = choose_flop_state(face, goal, 1);  // the first attempt's edge
  ASSERT_NE(attempt1, choose_flop_state(face, goal, 0));

  StrutBench b(2);
  ASSERT_TRUE(b.node.init());
  b.set_goal(goal);
  b.set_contacts(topo::face_node_mask(face));
  b.cycle(5);
  ASSERT_EQ(b.node.telemetry().flop_state, choose_flop_state(face, goal, 0));
  ASSERT_EQ(b.node.telemetry().recovery, RecoveryKind::kNone);

  // One other board on attempt 1: four boards (this one and three peers) roll the best edge.
  b.peer_recovery[4] = static_cast<std::uint8_t>(RecoveryKind::kStalledFlop);
  b.peer_flop_state[4] = static_cast<std::uint8_t>(attempt1);
  b.cycle(3);
  EXPECT_EQ(b.node.telemetry().flop_state, choose_flop_state(face, goal, 0));
  EXPECT_EQ(b.node.telemetry().recovery, RecoveryKind::kNone);

  // The five others on attempt 1 (a board can lag its peers by a cycle or two at a switch; 2
  // against 3 and 3 against 3 keep their own choices too): joined at once.
  for (int r : {0, 1, 3, 5}) {
    b.peer_recovery[static_cast<std::size_t>(r)] = b.peer_recovery[4];
    b.peer_flop_state[static_cast<std::size_t>(r)] = b.peer_flop_state[4];
  }
  b.cycle(2);
  EXPECT_EQ(b.node.telemetry().flop_state, attempt1);
  EXPECT_EQ(b.node.telemetry().recovery, RecoveryKind::kStalledFlop);
  EXPECT_EQ(b.node.telemetry().recovery_attempt, 1);
  EXPECT_EQ(last_status(b).flop_state, attempt1);
}

TEST(StrutNodeRecovery, NoStalledFlopWhileAnotherBoardsDrivesStillMove) {
  const int face = 0;
  StrutBench b(2);
  ASSERT_TRUE(b.node.init());
  b.set_goal(to_vec3f(topo::kFaceList[face].edge_outward_x6(0)));
  b.set_contacts(topo::face_node_mask(face));
  b.peers_settled = false;  // e.g. slow motors on the other struts
  b.cycle(4 * static_cast<int>(kRecovery.flop_timeout_us / 10'000));
  EXPECT_TRUE(b.node.telemetry().drives_settled) << "its own stand still";
  EXPECT_EQ(b.node.telemetry().recovery, RecoveryKind::kNone);
  b.peers_settled = true;
  const int n = cycles_until(b, RecoveryKind::kStalledFlop, 200);
  EXPECT_GE(n, static_cast<int>(kRecovery.flop_timeout_us / 10'000));
  EXPECT_LE(n, static_cast<int>(kRecovery.flop_timeout_us / 10'000) + 5);
}

}  // namespace
}  // namespace sb::fw::test
