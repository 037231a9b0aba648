// Proves the recovery supervisor on synthetic inputs: each recovery starts exactly at its bound
// and not a cycle before, tries what it says in the order it says, ends on the evidence it names,
// gives up at its bound and then holds until the face changes; stale data starts nothing.
#include <gtest/gtest.h>

#include <bit>

#include "firmware/control/flop_edge.hpp"
#include "firmware/control/recovery.hpp"
#include "firmware/state/contact_assembler.hpp"

namespace sb::fw {
namespace {

constexpr std::uint64_t kCycle_us = 10'000;

// Two faces sharing an edge, and the four nodes of both: a rest on two faces at once.
struct TwoFaces {
  int a = kNoFace;
  int b = kNoFace;
  unsigned nodes = 0;
};

TwoFaces first_two_face_rest() {
  for (int a = 0; a < topo::kFaces; ++a) {
    for (int b = a + 1; b < topo::kFaces; ++b) {
      const unsigned ma = topo::face_node_mask(a);
      const unsigned mb = topo::face_node_mask(b);
      if (std::popcount(ma & mb) == 2) return {a, b, ma | mb};
    }
  }
  return {};
}

// A strut and two faces that its silence makes look alike: the known bits fit both.
struct MirrorFaces {
  int strut = -1;
  unsigned contacts = 0;
  unsigned known = 0;
  std::uint32_t faces = 0;
};

MirrorFaces first_mirror_faces() {
  for (int r = 0; r < topo::kRods; ++r) {
    const unsigned known = kAllNodesMask & ~(3u << (2 * r));
    for (int f = 0; f < topo::kFaces; ++f) {
      const unsigned contacts = topo::face_node_mask(f) & known;
      const std::uint32_t fitting = faces_fitting(contacts, known);
      if (std::popcount(fitting) == 2) return {r, contacts, known, fitting};
    }
  }
  return {};
}

class Feed {
 public:
  explicit Feed(RecoveryConfig config = {}) : sup(config) {
    in.may_recover = true;
    in.drives_settled = true;
  }

  RecoveryDecision step() {
    in.now_us += kCycle_us;
    return sup.update(in);
  }
  // Steps until that cycle too, and says whether every step decided `want`.
  bool steps_decide(std::uint64_t since_us, std::uint64_t us, const RecoveryDecision& want) {
    bool all = true;
    while (in.now_us < since_us + us) all = step() == want && all;
    return all;
  }
  // Steps until (and including) the cycle at which `us` have passed since `since_us`.
  RecoveryDecision step_until(std::uint64_t since_us, std::uint64_t us) {
    RecoveryDecision d;
    while (in.now_us < since_us + us) d = step();
    return d;
  }
  void unknown_with(unsigned contacts, unsigned known = kAllNodesMask) {
    in.face = kNoFace;
    in.have_word = true;
    in.contacts = static_cast<std::uint16_t>(contacts & known);
    in.known = static_cast<std::uint16_t>(known);
  }

  RecoverySupervisor sup;
  RecoveryInputs in{};
};

const RecoveryConfig kConfig{};
constexpr auto kRoll = RecoveryAction::kRoll;
constexpr auto kNeutral = RecoveryAction::kNeutral;
constexpr auto kHold = RecoveryAction::kHold;

// Nodes 3, 4 and 8 are no face: seen in HIL, a robot resting on them held for ever.
constexpr unsigned kFaceless348 = (1u << 3) | (1u << 4) | (1u << 8);

TEST(Recovery, TheContactWordsOfTheIssueAreFacelessAndTwoFaceRests) {
  EXPECT_EQ(faces_fitting(kFaceless348, kAllNodesMask), 0u);
  const unsigned rest3_5_8_10 = (1u << 3) | (1u << 5) | (1u << 8) | (1u << 10);
  EXPECT_EQ(std::popcount(faces_fitting(rest3_5_8_10, kAllNodesMask)), 2);
  const TwoFaces two = first_two_face_rest();
  ASSERT_NE(two.a, kNoFace);
  EXPECT_EQ(faces_fitting(two.nodes, kAllNodesMask), (1u << two.a) | (1u << two.b));
  const MirrorFaces m = first_mirror_faces();
  ASSERT_GE(m.strut, 0);
}

TEST(Recovery, FacelessRestMovesToNeutralExactlyAtTheBoundAndEndsOnAFace) {
  Feed f;
  f.unknown_with(kFaceless348);
  const std::uint64_t t0 = f.in.now_us + kCycle_us;  // the first unknown cycle
  RecoveryDecision d = f.step_until(t0, kConfig.unknown_rest_timeout_us - kCycle_us);
  EXPECT_EQ(d.action, kRoll) << "one cycle before the bound nothing happens";
  EXPECT_EQ(f.sup.kind(), RecoveryKind::kNone);
  d = f.step();
  EXPECT_EQ(d.action, kNeutral);
  EXPECT_EQ(f.sup.kind(), RecoveryKind::kFacelessRest);
  EXPECT_EQ(f.sup.counters().started[1], 1u);
  for (int i = 0; i < 50; ++i) EXPECT_EQ(f.step().action, kNeutral);
  f.in.face = 4;  // the neutral shape put it on a face
  d = f.step();
  EXPECT_EQ(d, RecoveryDecision{});
  EXPECT_EQ(f.sup.kind(), RecoveryKind::kNone);
  EXPECT_EQ(f.sup.counters().succeeded[1], 1u);
  EXPECT_EQ(f.sup.counters().gave_up[1], 0u);
}

TEST(Recovery, FacelessRestGivesUpAtItsBoundAndHoldsUntilTheFaceChanges) {
  Feed f;
  f.unknown_with(kFaceless348);
  f.step_until(f.in.now_us + kCycle_us, kConfig.unknown_rest_timeout_us);
  ASSERT_EQ(f.sup.kind(), RecoveryKind::kFacelessRest);
  const std::uint64_t started = f.in.now_us;
  EXPECT_EQ(f.step_until(started, kConfig.neutral_timeout_us - kCycle_us).action, kNeutral);
  EXPECT_FALSE(f.sup.gave_up());
  EXPECT_EQ(f.step().action, kHold);
  EXPECT_TRUE(f.sup.gave_up());
  EXPECT_EQ(f.sup.counters().gave_up[1], 1u);
  for (int i = 0; i < 500; ++i) ASSERT_EQ(f.step().action, kHold) << "holds, and says so";
  EXPECT_TRUE(f.sup.gave_up());
  f.in.face = 7;  // someone set it on a face
  EXPECT_EQ(f.step(), RecoveryDecision{});
  EXPECT_FALSE(f.sup.gave_up());
  EXPECT_EQ(f.sup.kind(), RecoveryKind::kNone);
}

TEST(Recovery, ResetAfterGivingUpForgetsItButKeepsTheCounts) {
  Feed f;
  f.unknown_with(kFaceless348);
  f.step_until(f.in.now_us,
               kConfig.unknown_rest_timeout_us + kConfig.neutral_timeout_us + kCycle_us);
  ASSERT_TRUE(f.sup.gave_up());
  f.sup.reset();
  EXPECT_FALSE(f.sup.gave_up());
  EXPECT_EQ(f.sup.counters().gave_up[1], 1u);
  EXPECT_EQ(f.step().action, kRoll);
}

TEST(Recovery, TwoFaceRestTriesTheFaceTowardTheGoalFirstThenTheOtherThenGivesUp) {
  const TwoFaces two = first_two_face_rest();
  // A goal along the best edge of face b puts b first although a has the lower number.
  const Vec3f toward_b = to_vec3f(topo::kFaceList[two.b].edge_outward_x6(0));
  ASSERT_GT(rank_flop_slots(two.b, toward_b).best_cos, rank_flop_slots(two.a, toward_b).best_cos);
  Feed f;
  f.in.goal_body = toward_b;
  f.unknown_with(two.nodes);
  const std::uint64_t t0 = f.in.now_us + kCycle_us;
  EXPECT_EQ(f.step_until(t0, kConfig.unknown_rest_timeout_us - kCycle_us), RecoveryDecision{});
  RecoveryDecision d = f.step();
  EXPECT_EQ(f.sup.kind(), RecoveryKind::kTwoFaceRest);
  EXPECT_EQ(d.action, kRoll);
  EXPECT_EQ(d.adopt_face, two.b);
  // The estimator took the guess; no new face follows.
  f.in.face = two.b;
  const std::uint64_t guessed = f.in.now_us;
  d = f.step_until(guessed, kConfig.guess_timeout_us - kCycle_us);
  EXPECT_EQ(d, RecoveryDecision{}) << "rolls from the guess until its bound";
  d = f.step();
  EXPECT_EQ(d.adopt_face, two.a) << "then the other candidate";
  EXPECT_EQ(f.sup.attempt(), 2);
  f.in.face = two.a;
  d = f.step_until(f.in.now_us, kConfig.guess_timeout_us - kCycle_us);
  EXPECT_EQ(d.action, kRoll);
  EXPECT_EQ(f.step().action, kHold);
  EXPECT_EQ(f.sup.counters().gave_up[2], 1u);
}

TEST(Recovery, TwoFaceRestSucceedsWhenTheRobotRollsOntoAnotherFace) {
  const TwoFaces two = first_two_face_rest();
  Feed f;
  f.in.goal_body = {1.0f, 0.3f, 0.1f};
  f.unknown_with(two.nodes);
  RecoveryDecision d = f.step_until(f.in.now_us + kCycle_us, kConfig.unknown_rest_timeout_us);
  ASSERT_NE(d.adopt_face, kNoFace);
  f.in.face = d.adopt_face;
  f.step();
  // A candidate again is no success (the leader may have named the other one) ...
  f.in.face = d.adopt_face == two.a ? two.b : two.a;
  f.step();
  EXPECT_EQ(f.sup.kind(), RecoveryKind::kTwoFaceRest);
  // ... a face outside the rest is.
  for (int g = 0; g < topo::kFaces; ++g) {
    if (g != two.a && g != two.b) {
      f.in.face = g;
      break;
    }
  }
  EXPECT_EQ(f.step(), RecoveryDecision{});
  EXPECT_EQ(f.sup.kind(), RecoveryKind::kNone);
  EXPECT_EQ(f.sup.counters().succeeded[2], 1u);
}

TEST(Recovery, AmbiguousFaceWithASilentStrutGuessesRetakesALostGuessAndSwitches) {
  const MirrorFaces m = first_mirror_faces();
  Feed f;
  f.in.goal_body = {0.0f, 1.0f, 0.0f};
  f.unknown_with(m.contacts, m.known);
  RecoveryDecision d = f.step_until(f.in.now_us + kCycle_us, kConfig.unknown_rest_timeout_us);
  EXPECT_EQ(f.sup.kind(), RecoveryKind::kAmbiguousFace);
  const int first = d.adopt_face;
  ASSERT_NE(first, kNoFace);
  EXPECT_NE(m.faces & (1u << first), 0u);
  // Still unknown next cycle (the estimator did not keep it): the same guess again.
  EXPECT_EQ(f.step().adopt_face, first);
  f.in.face = first;
  int second = kNoFace;
  int cycles = 0;
  while (second == kNoFace && cycles < 1000) {
    second = f.step().adopt_face;
    ++cycles;
  }
  EXPECT_EQ(cycles, static_cast<int>(kConfig.guess_timeout_us / kCycle_us) - 1)
      << "the switch comes at the guess's bound";
  EXPECT_NE(second, first);
  EXPECT_NE(m.faces & (1u << second), 0u);
  EXPECT_EQ(f.sup.counters().started[3], 1u);
  // The estimator did not take the switch (it kept the first face): the second guess again, every
  // cycle until it does.
  for (int i = 0; i < 5; ++i) EXPECT_EQ(f.step().adopt_face, second) << "cycle " << i;
  f.in.face = second;
  EXPECT_EQ(f.step(), RecoveryDecision{});
}

TEST(Recovery, AGuessWhoseFlopIsUnderWayAtTheBoundIsWaitedForNotCutShort) {
  const MirrorFaces m = first_mirror_faces();
  Feed f;
  f.in.goal_body = {0.0f, 1.0f, 0.0f};
  f.unknown_with(m.contacts, m.known);
  const int first =
      f.step_until(f.in.now_us + kCycle_us, kConfig.unknown_rest_timeout_us).adopt_face;
  ASSERT_EQ(f.sup.kind(), RecoveryKind::kAmbiguousFace);
  const std::uint64_t guessed = f.in.now_us;
  f.in.face = first;  // taken
  f.step_until(guessed, kConfig.guess_timeout_us - 50 * kCycle_us);
  f.in.face = kNoFace;  // tipping over an edge: the contacts fit no face for now
  // Past the guess bound, up to the unknown bound from the tip: the same guess, no switch, no
  // give-up.
  const std::uint64_t tipped = f.in.now_us + kCycle_us;
  EXPECT_TRUE(f.steps_decide(tipped, kConfig.unknown_rest_timeout_us - kCycle_us,
                             RecoveryDecision{RecoveryAction::kRoll, 0, first}));
  EXPECT_EQ(f.sup.attempt(), 1);
  EXPECT_FALSE(f.sup.gave_up());
  // No face came within the unknown bound: the robot left the rest for no face; the recovery ends,
  // neither a success nor a give-up, and the faceless-rest recovery can start.
  EXPECT_EQ(f.step(), RecoveryDecision{});
  EXPECT_EQ(f.sup.kind(), RecoveryKind::kNone);
  EXPECT_EQ(f.sup.counters().succeeded[3], 0u);
  EXPECT_EQ(f.sup.counters().gave_up[3], 0u);

  // A guess never taken is no flop under way: at the bound the next one is tried.
  Feed g;
  g.in.goal_body = {0.0f, 1.0f, 0.0f};
  g.unknown_with(m.contacts, m.known);
  g.step_until(g.in.now_us + kCycle_us, kConfig.unknown_rest_timeout_us);
  const std::uint64_t g0 = g.in.now_us;
  g.step_until(g0, kConfig.guess_timeout_us - kCycle_us);
  EXPECT_NE(g.step().adopt_face, first);
  EXPECT_EQ(g.sup.attempt(), 2);
}

TEST(Recovery, StalledFlopReleasesThenTriesTheNextEdgesAndTheBestLast) {
  for (const int face : {2, 19}) {  // a closed face (3 edges) and an open one (2)
    const int edges = topo::kFaceList[face].flop_edge_count();
    Feed f;
    f.in.face = face;
    f.in.goal_body = {0.3f, 0.4f, 0.5f};
    const std::uint64_t t0 = f.in.now_us + kCycle_us;
    EXPECT_EQ(f.step_until(t0, kConfig.flop_timeout_us - kCycle_us), RecoveryDecision{});
    EXPECT_EQ(f.sup.kind(), RecoveryKind::kNone);
    EXPECT_EQ(f.step().action, kNeutral) << "face " << face;
    EXPECT_EQ(f.sup.kind(), RecoveryKind::kStalledFlop);
    for (int attempt = 1; attempt <= edges; ++attempt) {
      const std::uint64_t released = f.in.now_us;
      EXPECT_EQ(f.step_until(released, kConfig.release_us - kCycle_us).action, kNeutral);
      const RecoveryDecision d = f.step();
      EXPECT_EQ(d.action, kRoll);
      EXPECT_EQ(d.edge_rank, attempt < edges ? attempt : 0) << "face " << face;
      EXPECT_EQ(f.sup.attempt(), attempt);
      const std::uint64_t tried = f.in.now_us;
      EXPECT_EQ(f.step_until(tried, kConfig.flop_timeout_us - kCycle_us).action, kRoll);
      const RecoveryDecision next = f.step();
      EXPECT_EQ(next.action, attempt < edges ? kNeutral : kHold);
    }
    EXPECT_TRUE(f.sup.gave_up());
    EXPECT_EQ(f.sup.counters().gave_up[4], 1u);
  }
}

TEST(Recovery, ABoardThatRestartedJoinsTheAttemptTheOthersRollWithTheirEdge) {
  for (const int face : {2, 19}) {
    const int edges = topo::kFaceList[face].flop_edge_count();
    for (int rank = 0; rank < edges; ++rank) {
      Feed f;  // fresh timers: a board that just restarted, rolling the normal rules
      f.in.face = face;
      f.in.goal_body = {0.3f, 0.4f, 0.5f};
      EXPECT_EQ(f.step(), RecoveryDecision{});
      f.in.join_stall_rank = rank;
      const RecoveryDecision d = f.step();
      EXPECT_EQ(d.action, kRoll);
      EXPECT_EQ(d.edge_rank, rank) << "face " << face;
      EXPECT_EQ(f.sup.kind(), RecoveryKind::kStalledFlop);
      EXPECT_EQ(f.sup.attempt(), rank == 0 ? edges : rank) << "the last attempt rolls the best";
      EXPECT_EQ(f.sup.counters().started[4], 1u);
      // Joined, it keeps the attempt's own bounds from the join on: the next attempt (or the
      // give-up after the last) comes one flop timeout later, not at once and not never.
      const std::uint64_t joined = f.in.now_us;
      EXPECT_TRUE(f.steps_decide(joined, kConfig.flop_timeout_us - kCycle_us, d));
      EXPECT_EQ(f.step().action, rank == 0 ? kHold : kNeutral);
    }
  }
}

TEST(Recovery, ABoardInTheReleaseOrAnotherAttemptSwitchesToTheJoinedOne) {
  Feed f;
  f.in.face = 2;
  f.in.goal_body = {1.0f, 0.0f, 0.0f};
  f.step_until(f.in.now_us + kCycle_us, kConfig.flop_timeout_us);
  ASSERT_EQ(f.sup.kind(), RecoveryKind::kStalledFlop);
  ASSERT_EQ(f.step().action, kNeutral) << "releasing before attempt 1";
  f.in.join_stall_rank = 2;
  RecoveryDecision d = f.step();
  EXPECT_EQ(d.action, kRoll);
  EXPECT_EQ(d.edge_rank, 2);
  EXPECT_EQ(f.sup.attempt(), 2);
  EXPECT_EQ(f.sup.counters().started[4], 1u) << "the same recovery, not a new one";
  f.in.join_stall_rank = -1;
  EXPECT_EQ(f.step().edge_rank, 2) << "and stays on it";
}

TEST(Recovery, StalledFlopSucceedsOnAnyNewFaceAndRestartsTheTimer) {
  Feed f;
  f.in.face = 2;
  f.in.goal_body = {1.0f, 0.0f, 0.0f};
  f.step_until(f.in.now_us + kCycle_us, kConfig.flop_timeout_us + kConfig.release_us);
  ASSERT_EQ(f.sup.kind(), RecoveryKind::kStalledFlop);
  f.in.face = 5;
  EXPECT_EQ(f.step(), RecoveryDecision{});
  EXPECT_EQ(f.sup.counters().succeeded[4], 1u);
  const std::uint64_t landed = f.in.now_us;
  EXPECT_EQ(f.step_until(landed, kConfig.flop_timeout_us - kCycle_us), RecoveryDecision{});
  EXPECT_EQ(f.step().action, kNeutral);
}

TEST(Recovery, StalledFlopCountsSettledTimeOnlyUpToTheHardBound) {
  Feed f;
  f.in.face = 4;
  f.in.goal_body = {1.0f, 0.0f, 0.0f};
  f.in.drives_settled = false;  // slow motors, still moving
  const std::uint64_t t0 = f.in.now_us + kCycle_us;
  EXPECT_TRUE(f.steps_decide(t0, 10 * kConfig.flop_timeout_us, RecoveryDecision{}));
  EXPECT_EQ(f.sup.kind(), RecoveryKind::kNone);
  // Settling starts the settled clock; a moment of motion restarts it.
  f.in.drives_settled = true;
  const std::uint64_t settled = f.in.now_us + kCycle_us;
  EXPECT_TRUE(f.steps_decide(settled, kConfig.flop_timeout_us - kCycle_us, RecoveryDecision{}));
  f.in.drives_settled = false;
  EXPECT_EQ(f.step(), RecoveryDecision{});
  f.in.drives_settled = true;
  const std::uint64_t again = f.in.now_us + kCycle_us;
  EXPECT_TRUE(f.steps_decide(again, kConfig.flop_timeout_us - kCycle_us, RecoveryDecision{}));
  EXPECT_EQ(f.step().action, kNeutral) << "settled for the bound on one face";

  Feed g;
  g.in.face = 4;
  g.in.drives_settled = false;
  const std::uint64_t g0 = g.in.now_us + kCycle_us;
  EXPECT_TRUE(g.steps_decide(g0, kConfig.flop_hard_timeout_us - kCycle_us, RecoveryDecision{}));
  EXPECT_EQ(g.step().action, kNeutral) << "on one face for the hard bound, settled or not";
}

// Tips the robot onto an edge of `face` (one endcap up) for `cycles`, then back down on all three;
// returns the decision of the cycle it is down again.
RecoveryDecision fall_back(Feed& f, int face, int cycles = 20) {
  const unsigned whole = topo::face_node_mask(face);
  f.in.face = face;  // the estimate keeps the face while two of its endcaps are down
  f.in.have_word = true;
  f.in.known = static_cast<std::uint16_t>(kAllNodesMask);
  f.in.contacts = static_cast<std::uint16_t>(whole & ~(1u << topo::kFaceList[face].nodes[2]));
  for (int i = 0; i < cycles; ++i) f.step();
  f.in.contacts = static_cast<std::uint16_t>(whole);
  return f.step();
}

TEST(Recovery, FallingBackOntoTheFaceIsAStalledFlopAtTheBoundAndNotOnceBefore) {
  Feed f;
  f.in.drives_settled = false;  // rocking: the drives never settle
  f.in.goal_body = {1.0f, 0.0f, 0.0f};
  for (int n = 1; n < kConfig.flop_fallbacks; ++n) {
    EXPECT_EQ(fall_back(f, 4), RecoveryDecision{}) << "fall-back " << n;
    for (int i = 0; i < 20; ++i) f.step();
    EXPECT_EQ(f.sup.kind(), RecoveryKind::kNone);
  }
  EXPECT_EQ(fall_back(f, 4).action, kNeutral) << "fall-back " << kConfig.flop_fallbacks;
  EXPECT_EQ(f.sup.kind(), RecoveryKind::kStalledFlop);
}

TEST(Recovery, FallBacksCountOnOneFaceOnlyAndABriefUnknownKeepsThem) {
  Feed f;
  f.in.drives_settled = false;
  f.in.goal_body = {1.0f, 0.0f, 0.0f};
  for (int n = 1; n < kConfig.flop_fallbacks; ++n) fall_back(f, 4);
  f.in.face = kNoFace;  // a moment unknown between two cycles on face 4
  f.step();
  EXPECT_EQ(fall_back(f, 4).action, kNeutral) << "an unknown moment is no flop";

  Feed g;
  g.in.drives_settled = false;
  g.in.goal_body = {1.0f, 0.0f, 0.0f};
  for (int n = 1; n < kConfig.flop_fallbacks; ++n) fall_back(g, 4);
  for (int n = 1; n < kConfig.flop_fallbacks; ++n) {
    EXPECT_EQ(fall_back(g, 5), RecoveryDecision{}) << "a flop to face 5 started a new count";
  }
  EXPECT_EQ(g.sup.kind(), RecoveryKind::kNone);
}

TEST(Recovery, AnAttemptThatFallsBackEndsAtTheBoundAndTheNextEdgeIsTried) {
  Feed f;
  f.in.drives_settled = false;
  f.in.goal_body = {1.0f, 0.0f, 0.0f};
  for (int n = 1; n < kConfig.flop_fallbacks; ++n) fall_back(f, 0);
  ASSERT_EQ(fall_back(f, 0).action, kNeutral);
  const std::uint64_t released = f.in.now_us;
  EXPECT_EQ(f.step_until(released, kConfig.release_us).edge_rank, 1);
  for (int n = 1; n < kConfig.flop_fallbacks; ++n) {
    const RecoveryDecision d = fall_back(f, 0);
    EXPECT_EQ(d.action, kRoll);
    EXPECT_EQ(d.edge_rank, 1) << "still the second edge after " << n;
  }
  EXPECT_EQ(fall_back(f, 0).action, kNeutral) << "released before the next edge";
  EXPECT_EQ(f.sup.attempt(), 2);
}

// On `face` for a few cycles, off it (unknown, on a word that fits no face) for `unknown_us`,
// then back on it; returns the decision of the cycle it is back.
RecoveryDecision leave_and_return(Feed& f, int face, std::uint64_t unknown_us) {
  f.in.face = face;
  f.in.have_word = false;
  for (int i = 0; i < 5; ++i) f.step();
  f.unknown_with(kFaceless348);
  const std::uint64_t left = f.in.now_us + kCycle_us;
  f.steps_decide(left, unknown_us - kCycle_us, RecoveryDecision{});
  f.in.face = face;
  f.in.have_word = false;
  return f.step();
}

TEST(Recovery, ABackOnTheFaceItLeftIsAFailedFlopFromTheBoundOnAndNotBefore) {
  Feed f;
  f.in.drives_settled = false;
  f.in.goal_body = {1.0f, 0.0f, 0.0f};
  EXPECT_EQ(leave_and_return(f, 0, kConfig.flop_return_unknown_us - kCycle_us), RecoveryDecision{})
      << "a moment off the face is no failed flop";
  EXPECT_EQ(f.sup.kind(), RecoveryKind::kNone);
  const RecoveryDecision d = leave_and_return(f, 0, kConfig.flop_return_unknown_us);
  EXPECT_EQ(d.action, kRoll);
  EXPECT_EQ(d.edge_rank, 1) << "the next edge at once, no release";
  EXPECT_EQ(f.sup.kind(), RecoveryKind::kStalledFlop);
  EXPECT_EQ(f.sup.attempt(), 1);
  EXPECT_EQ(f.sup.counters().started[4], 1u);
}

TEST(Recovery, FailedFlopsInARowTryEveryEdgeTheBestLastThenGiveUp) {
  for (const int face : {2, 19}) {  // three edges and two
    const int edges = topo::kFaceList[face].flop_edge_count();
    Feed f;
    f.in.drives_settled = false;
    f.in.goal_body = {0.3f, 0.4f, 0.5f};
    for (int attempt = 1; attempt <= edges; ++attempt) {
      const RecoveryDecision d = leave_and_return(f, face, kConfig.flop_return_unknown_us);
      EXPECT_EQ(d.action, kRoll);
      EXPECT_EQ(d.edge_rank, attempt < edges ? attempt : 0) << "face " << face;
      EXPECT_EQ(f.sup.attempt(), attempt);
    }
    EXPECT_EQ(f.sup.counters().started[4], 1u) << "one recovery, " << edges << " attempts";
    EXPECT_EQ(leave_and_return(f, face, kConfig.flop_return_unknown_us).action, kHold);
    EXPECT_TRUE(f.sup.gave_up());
    EXPECT_EQ(f.sup.counters().gave_up[4], 1u);
  }
}

TEST(Recovery, AFailedFlopPutBackByTheNeutralShapeCountsBothRecoveries) {
  Feed f;
  f.in.drives_settled = false;
  f.in.goal_body = {1.0f, 0.0f, 0.0f};
  const RecoveryDecision d =
      leave_and_return(f, 0, kConfig.unknown_rest_timeout_us + kConfig.release_us);
  EXPECT_EQ(f.sup.counters().started[1], 1u);
  EXPECT_EQ(f.sup.counters().succeeded[1], 1u) << "the neutral shape did put it on a face";
  EXPECT_EQ(d.edge_rank, 1);
  EXPECT_EQ(f.sup.kind(), RecoveryKind::kStalledFlop);
}

TEST(Recovery, AnAttemptOffTheFaceIsJudgedWhereItLands) {
  Feed f;
  f.in.drives_settled = false;
  f.in.goal_body = {1.0f, 0.0f, 0.0f};
  ASSERT_EQ(leave_and_return(f, 0, kConfig.flop_return_unknown_us).edge_rank, 1);
  f.unknown_with(kFaceless348);  // the flop over the second edge is under way
  for (int i = 0; i < 20; ++i) EXPECT_EQ(f.step(), RecoveryDecision{});
  EXPECT_EQ(f.sup.counters().succeeded[4], 0u) << "off the face is not yet a success";
  f.in.face = 5;
  EXPECT_EQ(f.step(), RecoveryDecision{});
  EXPECT_EQ(f.sup.counters().succeeded[4], 1u) << "another face is";
  EXPECT_EQ(f.sup.kind(), RecoveryKind::kNone);

  Feed g;  // off the face for the faceless bound, and put back on it: the next attempt
  g.in.drives_settled = false;
  g.in.goal_body = {1.0f, 0.0f, 0.0f};
  ASSERT_EQ(leave_and_return(g, 0, kConfig.flop_return_unknown_us).edge_rank, 1);
  g.unknown_with(kFaceless348);
  const std::uint64_t off = g.in.now_us + kCycle_us;
  EXPECT_TRUE(g.steps_decide(off, kConfig.unknown_rest_timeout_us - kCycle_us, RecoveryDecision{}));
  EXPECT_EQ(g.step().action, kNeutral) << "unknown for the bound: the faceless rest's";
  EXPECT_EQ(g.sup.kind(), RecoveryKind::kFacelessRest);
  g.in.face = 0;
  g.in.have_word = false;
  const RecoveryDecision d = g.step();
  const int edges = topo::kFaceList[0].flop_edge_count();
  EXPECT_EQ(d.edge_rank, 2 < edges ? 2 : 0) << "the next edge, the best one last";
  EXPECT_EQ(g.sup.attempt(), 2);
  EXPECT_EQ(g.sup.counters().started[4], 1u) << "one recovery, its second attempt";
  EXPECT_EQ(g.sup.counters().succeeded[4], 0u);
  EXPECT_EQ(g.sup.counters().succeeded[1], 1u);

  Feed h;  // a moment off the face ends the attempt: the normal rules again, nothing counted
  h.in.drives_settled = false;
  h.in.goal_body = {1.0f, 0.0f, 0.0f};
  ASSERT_EQ(leave_and_return(h, 0, kConfig.flop_return_unknown_us).edge_rank, 1);
  h.unknown_with(kFaceless348);
  for (int i = 0; i < 3; ++i) h.step();
  h.in.face = 0;
  h.in.have_word = false;
  EXPECT_EQ(h.step(), RecoveryDecision{});
  EXPECT_EQ(h.sup.kind(), RecoveryKind::kNone);
  h.in.face = 5;
  h.step();
  EXPECT_EQ(h.sup.counters().succeeded[4], 0u) << "the ended attempt is not judged later";
}

TEST(Recovery, StaleDataStartsNothingAndEndsARecoveryWithoutCallingItASuccess) {
  Feed f;
  f.unknown_with(kFaceless348);
  f.in.may_recover = false;
  EXPECT_EQ(f.step_until(f.in.now_us, 5 * kConfig.unknown_rest_timeout_us), RecoveryDecision{});
  EXPECT_EQ(f.sup.kind(), RecoveryKind::kNone);
  f.in.may_recover = true;
  f.step_until(f.in.now_us + kCycle_us, kConfig.unknown_rest_timeout_us);
  ASSERT_EQ(f.sup.kind(), RecoveryKind::kFacelessRest);
  f.in.may_recover = false;
  EXPECT_EQ(f.step(), RecoveryDecision{});
  EXPECT_EQ(f.sup.kind(), RecoveryKind::kNone);
  EXPECT_EQ(f.sup.counters().started[1], 1u);
  EXPECT_EQ(f.sup.counters().succeeded[1], 0u);
  EXPECT_EQ(f.sup.counters().gave_up[1], 0u);
}

TEST(Recovery, DisabledNeverActs) {
  RecoveryConfig off;
  off.enabled = false;
  Feed f(off);
  f.unknown_with(kFaceless348);
  EXPECT_EQ(f.step_until(f.in.now_us, 30'000'000), RecoveryDecision{});
  f.in.face = 3;
  EXPECT_EQ(f.step_until(f.in.now_us, 30'000'000), RecoveryDecision{});
  EXPECT_EQ(f.sup.kind(), RecoveryKind::kNone);
}

}  // namespace
}  // namespace sb::fw
