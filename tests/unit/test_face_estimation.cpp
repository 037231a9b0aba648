// Proves the contact assembly (own bits local, others fresh from the bus) and the face estimate:
// a defined answer for all 4096 contact patterns from every previous face, checked as properties,
// and the flop behaviour of the paper (the old face holds until the robot lands on the new one).
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <vector>

#include "firmware/state/contact_assembler.hpp"
#include "firmware/state/face_estimator.hpp"

namespace sb::fw {
namespace {

constexpr unsigned kPatterns = 1u << topo::kNodes;

unsigned mask_of(int face) {
  return topo::face_node_mask(face);
}

// Faces consistent with a pattern, computed independently of face_candidates: by node triples.
std::vector<int> consistent_faces(unsigned c) {
  std::vector<int> inside;
  std::vector<int> covering;
  for (int a = 0; a < topo::kNodes; ++a) {
    for (int b = a + 1; b < topo::kNodes; ++b) {
      for (int d = b + 1; d < topo::kNodes; ++d) {
        const int f = topo::face_index_of(a, b, d);
        if (f < 0) continue;
        const unsigned m = (1u << a) | (1u << b) | (1u << d);
        if ((c & m) == m) inside.push_back(f);
        if ((c & ~m) == 0) covering.push_back(f);
      }
    }
  }
  return inside.empty() ? covering : inside;
}

ContactSnapshot complete(unsigned contacts) {
  return {static_cast<std::uint16_t>(contacts), kAllNodesMask};
}

TEST(ContactAssembler, OwnBitsLocalOthersFromTheBusWhileFresh) {
  ContactAssembler a(2, 50'000);
  const std::uint64_t t0 = 1'000'000;
  EXPECT_EQ(a.snapshot(t0).known, 0u) << "nothing heard yet";
  a.set_own(true, false, true, t0);
  a.on_status(2, false, true, true, t0);  // a frame claiming to be us is ignored
  for (int r = 0; r < topo::kRods; ++r) {
    if (r != 2) a.on_status(r, r % 2 == 0, true, true, t0);
  }
  const ContactSnapshot s = a.snapshot(t0 + 50'000);
  EXPECT_TRUE(s.complete());
  EXPECT_EQ(s.contacts & strut_node_mask(2), 1u << 4) << "own bits come from the sensors";
  EXPECT_EQ((s.contacts >> 0) & 3u, 3u);
  EXPECT_EQ((s.contacts >> 2) & 3u, 2u);
  // One microsecond past the timeout every strut heard at t0 is unknown.
  a.set_own(true, false, true, t0 + 50'001);
  a.on_status(5, true, true, true, t0 + 40'000);
  const ContactSnapshot late = a.snapshot(t0 + 50'001);
  EXPECT_EQ(late.known, strut_node_mask(2) | strut_node_mask(5));
  EXPECT_EQ(a.unknown_struts(t0 + 50'001), 0b011011);
  a.on_status(5, true, true, false, t0 + 50'001);
  EXPECT_EQ(a.snapshot(t0 + 50'001).known, strut_node_mask(2)) << "an invalid report is unknown";
  a.set_own(true, false, false, t0 + 50'001);
  EXPECT_EQ(a.snapshot(t0 + 50'001).known, 0u) << "own invalid sensors are unknown";
}

TEST(FaceRule, EveryPatternFromEveryPreviousFaceHasADefinedConsistentAnswer) {
  for (int last = kNoFace; last < topo::kFaces; ++last) {
    for (unsigned c = 0; c < kPatterns; ++c) {
      const FaceDecision d = decide_face(c, last);
      const int n = std::popcount(c);
      const std::vector<int> cand = consistent_faces(c);
      const int exact =
          n == 3 ? topo::face_index_of(std::countr_zero(c), std::countr_zero(c & (c - 1)),
                                       31 - std::countl_zero(c))
                 : -1;
      SCOPED_TRACE(testing::Message() << "last " << last << " pattern " << c);
      if (c == 0) {
        EXPECT_EQ(d, (FaceDecision{FaceEvidence::kNone, last})) << "airborne says nothing";
        continue;
      }
      ASSERT_NE(d.evidence, FaceEvidence::kNone);
      if (exact >= 0) {
        EXPECT_EQ(d, (FaceDecision{FaceEvidence::kFace, exact})) << "three contacts name a face";
        continue;
      }
      if (last >= 0) {
        const unsigned m = mask_of(last);
        if ((c & m) == c || (c & m) == m) {
          EXPECT_EQ(d.face, last) << "a subset or superset of the old face keeps it";
        }
      }
      if (d.evidence == FaceEvidence::kFace) {
        ASSERT_GE(d.face, 0);
        ASSERT_LT(d.face, topo::kFaces);
        if (d.face != last) {
          ASSERT_EQ(cand.size(), 1u) << "a new face only when it is the only consistent one";
          EXPECT_EQ(d.face, cand[0]);
          EXPECT_FALSE(last >= 0 && std::find(cand.begin(), cand.end(), last) != cand.end());
        } else {
          const bool consistent = std::find(cand.begin(), cand.end(), last) != cand.end();
          EXPECT_TRUE(consistent || std::popcount(c & mask_of(last)) >= 2)
              << "the old face is kept only when the pattern still fits it";
        }
      } else {
        EXPECT_EQ(d.face, kNoFace);
        EXPECT_NE(cand.size(), 1u);
        if (last >= 0) {
          EXPECT_LT(std::popcount(c & mask_of(last)), 2);
          EXPECT_TRUE(std::find(cand.begin(), cand.end(), last) == cand.end());
        }
      }
      if (last == kNoFace) {
        EXPECT_EQ(d.evidence == FaceEvidence::kFace, cand.size() == 1u)
            << "from nothing, a face is known exactly when one face fits";
      }
    }
  }
}

TEST(FaceRule, PatternsWithFourOrMoreContactsPickFacesFullyInContact) {
  for (unsigned c = 0; c < kPatterns; ++c) {
    if (std::popcount(c) < 4) continue;
    const FaceDecision d = decide_face(c, kNoFace);
    if (d.evidence == FaceEvidence::kFace) {
      EXPECT_EQ(c & mask_of(d.face), mask_of(d.face));
    }
  }
}

class FaceEstimatorTest : public testing::Test {
 protected:
  static constexpr int kDebounce = 3;
  static constexpr std::uint32_t kHold_us = 200'000;
  static constexpr std::uint64_t kCycle_us = 10'000;

  FaceEstimate feed(unsigned contacts, int times = kDebounce) {
    FaceEstimate e;
    for (int i = 0; i < times; ++i) e = feed_snapshot(complete(contacts));
    return e;
  }
  FaceEstimate feed_snapshot(ContactSnapshot s) {
    now_us += kCycle_us;
    return est.update(s, now_us);
  }

  FaceEstimator est{FaceEstimatorConfig{kDebounce, kHold_us}};
  std::uint64_t now_us = 0;
};

// The estimator's answer after a steady pattern is the rule's answer, for every pattern and
// previous face.
TEST_F(FaceEstimatorTest, SteadyPatternGivesTheRulesAnswerForAllPatterns) {
  for (int last = kNoFace; last < topo::kFaces; ++last) {
    for (unsigned c = 0; c < kPatterns; ++c) {
      est = FaceEstimator{FaceEstimatorConfig{kDebounce, kHold_us}};
      if (last >= 0) {
        ASSERT_EQ(feed(mask_of(last)).face, last);
      }
      const FaceEstimate e = feed(c);
      const FaceDecision d = decide_face(c, last);
      EXPECT_EQ(e.face, d.face) << "last " << last << " pattern " << c;
      const FaceStatus expected = d.evidence == FaceEvidence::kFace ? FaceStatus::kOnFace
                                  : d.face == kNoFace               ? FaceStatus::kUnknown
                                                                    : FaceStatus::kHolding;
      EXPECT_EQ(e.status, expected) << "last " << last << " pattern " << c;
    }
  }
}

// A flop: standing on face L, the robot lifts one node and pivots on the edge, then lands on the
// face across that edge. Every face, every edge.
TEST_F(FaceEstimatorTest, FlopKeepsTheOldFaceUntilTheNewFaceLands) {
  for (int from = 0; from < topo::kFaces; ++from) {
    for (int slot = 0; slot < 3; ++slot) {
      est = FaceEstimator{FaceEstimatorConfig{kDebounce, kHold_us}};
      const topo::Edge e = topo::kFaceList[from].edge(slot);
      int to = kNoFace;
      for (int f = 0; f < topo::kFaces; ++f) {
        if (f != from && topo::kFaceList[f].has(e.a) && topo::kFaceList[f].has(e.b)) to = f;
      }
      ASSERT_NE(to, kNoFace);
      ASSERT_EQ(feed(mask_of(from)).face, from);
      const unsigned edge = (1u << e.a) | (1u << e.b);
      EXPECT_EQ(feed(edge, 50), (FaceEstimate{from, FaceStatus::kOnFace}))
          << "pivoting for half a second on the edge still counts as the old state";
      EXPECT_EQ(feed(1u << e.a, 5).face, from) << "rocking onto one endcap";
      EXPECT_EQ(feed(0, 5).face, from) << "a short hop";
      EXPECT_EQ(feed(mask_of(from) | mask_of(to), kDebounce).face, from) << "both faces touch";
      EXPECT_EQ(feed(mask_of(to), kDebounce - 1).face, from) << "not yet debounced";
      EXPECT_EQ(feed(mask_of(to), 1).face, to) << "landed";
    }
  }
}

TEST_F(FaceEstimatorTest, BouncingContactDoesNotFlipTheFace) {
  const int a = 0;
  ASSERT_EQ(feed(mask_of(a)).face, a);
  // A node outside face a chatters on and off every cycle: never debounced, the face holds.
  const unsigned other = (~mask_of(a)) & ((1u << topo::kNodes) - 1u);
  const unsigned stray = other & (~other + 1u);
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(feed(mask_of(a) | stray, 1).face, a);
    EXPECT_EQ(feed(mask_of(a), 1).face, a);
  }
}

TEST_F(FaceEstimatorTest, AirborneHoldsForABoundedTimeThenUnknown) {
  ASSERT_EQ(feed(mask_of(7)).face, 7);
  const std::uint64_t supported = now_us;
  FaceEstimate e;
  while (now_us + kCycle_us - supported <= kHold_us) {
    e = feed(0, 1);
    ASSERT_EQ(e, (FaceEstimate{7, FaceStatus::kHolding}));
  }
  e = feed(0, 1);
  EXPECT_EQ(e, (FaceEstimate{kNoFace, FaceStatus::kUnknown}));
  EXPECT_EQ(feed(mask_of(7) & (mask_of(7) - 1u)).face, kNoFace)
      << "after the hold, an edge alone does not bring the old face back";
}

TEST_F(FaceEstimatorTest, StaleDataHoldsThenUnknownAndRestartsTheDebounce) {
  ASSERT_EQ(feed(mask_of(3)).face, 3);
  const ContactSnapshot stale{static_cast<std::uint16_t>(mask_of(3)),
                              static_cast<std::uint16_t>(kAllNodesMask & ~strut_node_mask(1))};
  EXPECT_EQ(feed_snapshot(stale), (FaceEstimate{3, FaceStatus::kHolding}));
  // A new face seen twice, then a stale sample, then once more: the count restarted.
  const int other = 12;
  feed(mask_of(other), 2);
  feed_snapshot(stale);
  EXPECT_EQ(feed(mask_of(other), 1).face, 3);
  EXPECT_EQ(feed(mask_of(other), 2).face, other);
  for (std::uint64_t t = 0; t <= kHold_us; t += kCycle_us) feed_snapshot(stale);
  EXPECT_EQ(est.estimate(), (FaceEstimate{kNoFace, FaceStatus::kUnknown}));
}

}  // namespace
}  // namespace sb::fw
