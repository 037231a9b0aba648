// Proves the contact assembly (own bits local, others fresh from the bus) and the face estimate:
// a defined answer for all 4096 contact patterns from every previous face, checked as properties,
// and the flop behaviour of the paper (the old face holds until the robot lands on the new one).
// With partial data (a strut stale): exactly the complete rule when every bit is known; with one
// strut unknown never a face the known bits contradict, and always the face the robot rests on.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <bit>
#include <set>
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

ContactSnapshot partial(unsigned contacts, unsigned known) {
  return {static_cast<std::uint16_t>(contacts), static_cast<std::uint16_t>(known)};
}

unsigned known_without(int strut) {
  return kAllNodesMask & ~static_cast<unsigned>(strut_node_mask(strut));
}

// The low bits of p, placed on the set bits of mask in order (bit-deposit).
unsigned spread(unsigned p, unsigned mask) {
  unsigned out = 0;
  for (int b = 0; b < topo::kNodes; ++b) {
    if (((mask >> b) & 1u) == 0) continue;
    if ((p & 1u) != 0) out |= 1u << b;
    p >>= 1;
  }
  return out;
}

// Face node masks from node triples, independently of topo::face_node_mask.
std::array<unsigned, topo::kFaces> triple_masks() {
  std::array<unsigned, topo::kFaces> out{};
  for (int a = 0; a < topo::kNodes; ++a) {
    for (int b = a + 1; b < topo::kNodes; ++b) {
      for (int d = b + 1; d < topo::kNodes; ++d) {
        const int f = topo::face_index_of(a, b, d);
        if (f >= 0) out[f] = (1u << a) | (1u << b) | (1u << d);
      }
    }
  }
  return out;
}
const std::array<unsigned, topo::kFaces> kTripleMask = triple_masks();

// The partial-data rule's inputs, by brute force: does some face contain every known contact, and
// which faces have every known node touching, every known contact inside, and >= 2 known contacts.
// And which faces have every known node touching, >= 2 of them (whatever else touches).
struct PartialEvidence {
  bool covered = false;
  std::vector<int> supported;
  std::vector<int> touching;
};
PartialEvidence partial_evidence(unsigned c, unsigned known) {
  PartialEvidence e;
  for (int f = 0; f < topo::kFaces; ++f) {
    const unsigned m = kTripleMask[f];
    if ((c & m) == (known & m) && std::popcount(c & m) >= 2) e.touching.push_back(f);
    if ((c & ~m) != 0) continue;
    e.covered = true;
    if ((c & m) == (known & m) && std::popcount(c & m) >= 2) e.supported.push_back(f);
  }
  return e;
}

// True when some value of the unknown bits makes the complete rule answer `face` from `last`.
bool complete_rule_allows(int face, unsigned c, unsigned known, int last) {
  const unsigned unknown = kAllNodesMask & ~known;
  for (unsigned u = 0; u < (1u << std::popcount(unknown)); ++u) {
    if (decide_face(c | spread(u, unknown), last).face == face) return true;
  }
  return false;
}

bool contains(const std::vector<int>& v, int x) {
  return std::find(v.begin(), v.end(), x) != v.end();
}

// kNoFace shares an edge with nothing (and is no index into kTripleMask).
bool share_an_edge(int f, int g) {
  if (f < 0 || g < 0) return false;
  return f != g && std::popcount(kTripleMask[f] & kTripleMask[g]) == 2;
}

// The only face of `faces` that shares an edge with `last`, or kNoFace.
int neighbour_of(const std::vector<int>& faces, int last) {
  if (last < 0) return kNoFace;
  int found = kNoFace;
  int n = 0;
  for (int f : faces) {
    if (share_an_edge(f, last)) {
      found = f;
      ++n;
    }
  }
  return n == 1 ? found : kNoFace;
}

// Faces other than f that leave the same known bits as f.
std::vector<int> twins_of(int f, unsigned known) {
  std::vector<int> out;
  for (int g = 0; g < topo::kFaces; ++g) {
    if (g != f && (kTripleMask[g] & known) == (kTripleMask[f] & known)) out.push_back(g);
  }
  return out;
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

TEST(FaceRulePartial, WithEveryBitKnownItIsExactlyTheCompleteRule) {
  for (int last = kNoFace; last < topo::kFaces; ++last) {
    for (unsigned c = 0; c < kPatterns; ++c) {
      ASSERT_EQ(decide_face(c, kAllNodesMask, last), decide_face(c, last))
          << "last " << last << " pattern " << c;
    }
  }
}

// 6 unknown struts x 2^10 known patterns x 21 previous faces, against a brute-force oracle.
TEST(FaceRulePartial, OneStrutUnknownAnswersOnlyFacesTheKnownBitsAllow) {
  for (int s = 0; s < topo::kRods; ++s) {
    const unsigned known = known_without(s);
    const unsigned unknown = kAllNodesMask & ~known;
    for (unsigned p = 0; p < (1u << std::popcount(known)); ++p) {
      const unsigned c = spread(p, known);
      for (int last = kNoFace; last < topo::kFaces; ++last) {
        SCOPED_TRACE(testing::Message() << "strut " << s << " pattern " << c << " last " << last);
        const FaceDecision d = decide_face(c, known, last);
        for (unsigned junk = 1; junk < 4; ++junk) {
          ASSERT_EQ(decide_face(c | spread(junk, unknown), known, last), d)
              << "bits outside the known mask are ignored";
        }
        if (c == 0) {
          ASSERT_EQ(d, (FaceDecision{FaceEvidence::kNone, last})) << "no known contact: hold";
          continue;
        }
        const PartialEvidence e = partial_evidence(c, known);
        if (!e.covered) {
          // Extra contacts: faces whose known nodes all touch, >= 2 of them, stand for the
          // complete rule's faces fully in contact.
          if (last >= 0 && contains(e.touching, last)) {
            ASSERT_EQ(d, (FaceDecision{FaceEvidence::kFace, last}));
          } else if (e.touching.size() == 1) {
            ASSERT_EQ(d, (FaceDecision{FaceEvidence::kFace, e.touching[0]}));
          } else {
            ASSERT_EQ(d, decide_face(c, last)) << "else the complete rule, unknown bits as 0";
          }
        } else if (last >= 0 && contains(e.supported, last)) {
          ASSERT_EQ(d, (FaceDecision{FaceEvidence::kFace, last})) << "the last face still fits";
        } else if (e.supported.size() == 1) {
          ASSERT_EQ(d, (FaceDecision{FaceEvidence::kFace, e.supported[0]})) << "the only fit";
        } else if (const int n = neighbour_of(e.supported, last); n != kNoFace) {
          ASSERT_EQ(d, (FaceDecision{FaceEvidence::kFace, n})) << "the only fit next to the last";
        } else {
          ASSERT_EQ(d, (FaceDecision{FaceEvidence::kNone, last})) << "not determined: hold";
        }
        if (d.evidence == FaceEvidence::kFace) {
          ASSERT_TRUE(complete_rule_allows(d.face, c, known, last))
              << "never a face the known bits contradict: the complete rule's answer for some "
                 "value of the missing bits";
        }
        if (std::popcount(c) == 3) {
          for (int f = 0; f < topo::kFaces; ++f) {
            if (kTripleMask[f] == c) {
              ASSERT_EQ(d, (FaceDecision{FaceEvidence::kFace, f}))
                  << "a face whose three nodes are known and touch is the face";
            }
          }
        }
      }
    }
  }
}

// No face holds both ends of a rod, so one missing strut hides at most one node of each face. The
// 20 faces then leave 19 known patterns: the two faces across the non-cable side whose apexes are
// the missing strut's ends look the same (a non-cable side is never a flop edge). Resting on any
// other face names it from every previous face -- in particular every face whose three nodes are
// known. Resting on one of the twins names it when the robot flopped onto it from a face sharing a
// cable edge with it, or was on it already.
TEST(FaceRulePartial, OneStrutUnknownStillNamesTheFaceTheRobotRestsOn) {
  for (int s = 0; s < topo::kRods; ++s) {
    const unsigned known = known_without(s);
    std::set<unsigned> seen;
    int with_hidden_node = 0;
    int twinned = 0;
    for (int f = 0; f < topo::kFaces; ++f) {
      SCOPED_TRACE(testing::Message() << "strut " << s << " face " << f);
      const unsigned hidden = mask_of(f) & ~known;
      ASSERT_LE(std::popcount(hidden), 1);
      with_hidden_node += hidden != 0 ? 1 : 0;
      const unsigned visible = mask_of(f) & known;
      seen.insert(visible);
      const std::vector<int> twins = twins_of(f, known);
      ASSERT_LE(twins.size(), 1u);
      if (!twins.empty()) {
        ++twinned;
        const int t = twins[0];
        ASSERT_NE(hidden, 0u);
        ASSERT_EQ(hidden | (mask_of(t) & ~known), static_cast<unsigned>(strut_node_mask(s)))
            << "the twins' apexes are the two ends of the missing strut";
        const int a = std::countr_zero(visible);
        const int b = 31 - std::countl_zero(visible);
        EXPECT_TRUE(topo::is_non_cable_edge(a, b)) << "twins share a non-cable side";
      }
      for (int last = kNoFace; last < topo::kFaces; ++last) {
        const FaceDecision d = decide_face(visible, known, last);
        if (twins.empty()) {
          EXPECT_EQ(d, (FaceDecision{FaceEvidence::kFace, f})) << "last " << last;
        } else if (last == twins[0]) {
          EXPECT_EQ(d, (FaceDecision{FaceEvidence::kFace, twins[0]}))
              << "from its twin (across the non-cable side) it cannot be told apart";
        } else if (last == f || share_an_edge(f, last)) {
          EXPECT_EQ(d, (FaceDecision{FaceEvidence::kFace, f})) << "last " << last;
        } else if (share_an_edge(twins[0], last)) {
          EXPECT_EQ(d, (FaceDecision{FaceEvidence::kFace, twins[0]}))
              << "last " << last << ": next to the twin, not to this face";
        } else {
          EXPECT_EQ(d, (FaceDecision{FaceEvidence::kNone, last})) << "last " << last;
        }
      }
    }
    EXPECT_EQ(with_hidden_node, 10) << "each endcap is on 5 faces";
    EXPECT_EQ(twinned, 2) << "one pair of twins per missing strut";
    EXPECT_EQ(seen.size(), static_cast<std::size_t>(topo::kFaces - 1));
  }
}

// With two struts unknown, two faces across a cable edge -- a real flop -- can leave the same known
// bits: the flop is invisible, which is why the board claims no state then. The rule itself still
// never answers a face the known bits contradict (15 pairs x 2^8 x 21).
TEST(FaceRulePartial, TwoStrutsUnknownCanHideAFlopButNeverContradictTheKnownBits) {
  int hidden_flops = 0;
  for (int s1 = 0; s1 < topo::kRods; ++s1) {
    for (int s2 = s1; s2 < topo::kRods; ++s2) {
      const unsigned known = known_without(s1) & known_without(s2);
      int here = 0;
      for (int f = 0; f < topo::kFaces; ++f) {
        for (int g : twins_of(f, known)) {
          const unsigned v = mask_of(f) & known;
          if (g > f && std::popcount(v) == 2 &&
              topo::is_cable(std::countr_zero(v), 31 - std::countl_zero(v)))
            ++here;
        }
      }
      if (s1 == s2) {
        EXPECT_EQ(here, 0) << "one strut missing never hides a flop across a cable edge";
        continue;
      }
      hidden_flops += here;
      for (unsigned p = 0; p < (1u << std::popcount(known)); ++p) {
        const unsigned c = spread(p, known);
        for (int last = kNoFace; last < topo::kFaces; ++last) {
          const FaceDecision d = decide_face(c, known, last);
          if (d.evidence != FaceEvidence::kFace) continue;
          ASSERT_TRUE(complete_rule_allows(d.face, c, known, last))
              << "struts " << s1 << "," << s2 << " pattern " << c << " last " << last;
        }
      }
    }
  }
  EXPECT_GT(hidden_flops, 0);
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

// Brief landings (face_estimator.hpp), on the patterns of a stall seen in closed loop: the robot
// on face {1,3,5} with endcap 7 down as well and endcap 5 so lightly loaded that its bit flickers.
class BriefLandingsTest : public FaceEstimatorTest {
 protected:
  static constexpr int kFace = 6;
  static constexpr unsigned kExtraNode = 1u << 7;
  const unsigned full = mask_of(kFace) | kExtraNode;                    // {1,3,5,7}
  const unsigned partial = (mask_of(kFace) & ~(1u << 5)) | kExtraNode;  // {1,3,7}
  const unsigned one_left = (mask_of(kFace) & (1u << 3)) | kExtraNode;  // {3,7}

  void SetUp() override {
    ASSERT_EQ(mask_of(kFace), (1u << 1) | (1u << 3) | (1u << 5));
    ASSERT_EQ(only_face_in_contact(full), kFace);
    ASSERT_EQ(decide_face(partial, kNoFace).evidence, FaceEvidence::kUnknown);
    ASSERT_EQ(decide_face(partial, kFace), (FaceDecision{FaceEvidence::kFace, kFace}));
    // Into the unknown state: endcaps 1 and 7, which share no face.
    ASSERT_EQ(feed((1u << 1) | kExtraNode).face, kNoFace);
  }
  // `gap` samples of the partial pattern, then one sample of the full one.
  FaceEstimate flicker(int gap) {
    feed(partial, gap);
    return feed(full, 1);
  }
};

TEST_F(BriefLandingsTest, AFaceKeptBrieflyFullyInContactEndsTheUnknownState) {
  EXPECT_EQ(flicker(20).face, kNoFace);
  EXPECT_EQ(flicker(20).face, kNoFace) << "two landings are not enough";
  EXPECT_EQ(feed(partial, 1).face, kNoFace);
  EXPECT_EQ(flicker(20), (FaceEstimate{kFace, FaceStatus::kOnFace})) << "the third is";
  EXPECT_EQ(feed(partial, 20), (FaceEstimate{kFace, FaceStatus::kOnFace}))
      << "and the rule then keeps it: two of its nodes are down";
}

TEST_F(BriefLandingsTest, LandingsFurtherApartThanTheWindowDoNotAddUp) {
  const int gap = static_cast<int>(FaceEstimatorConfig{}.landing_window_us / kCycle_us) + 5;
  for (int k = 0; k < 5; ++k) EXPECT_EQ(flicker(gap).face, kNoFace) << k;
}

TEST_F(BriefLandingsTest, LandingsBeforeTheStateWasLostDoNotCount) {
  for (int k = 0; k < 3; ++k) flicker(20);
  ASSERT_EQ(feed(partial, 1).face, kFace);
  // Lost again: one node of the face left.
  ASSERT_EQ(feed(one_left), (FaceEstimate{kNoFace, FaceStatus::kUnknown}));
  EXPECT_EQ(flicker(20).face, kNoFace) << "counting starts again from the loss";
  EXPECT_EQ(flicker(20).face, kNoFace);
  EXPECT_EQ(flicker(20).face, kFace);
}

TEST_F(BriefLandingsTest, OnlyCompleteDataCounts) {
  ContactSnapshot s = complete(full);
  s.known = static_cast<std::uint16_t>(kAllNodesMask & ~(3u << 10));  // strut 5 stale
  for (int k = 0; k < 3; ++k) {
    feed(partial, 20);
    feed_snapshot(s);
  }
  EXPECT_EQ(feed(partial, 1).face, kNoFace);
}

// The estimator's answer after a steady partial pattern is the partial rule's, for every missing
// strut, known pattern and previous face.
TEST_F(FaceEstimatorTest, SteadyPartialPatternGivesThePartialRulesAnswer) {
  for (int s = 0; s < topo::kRods; ++s) {
    const unsigned known = known_without(s);
    for (unsigned p = 0; p < (1u << std::popcount(known)); ++p) {
      const unsigned c = spread(p, known);
      for (int last = kNoFace; last < topo::kFaces; ++last) {
        est = FaceEstimator{FaceEstimatorConfig{kDebounce, kHold_us}};
        if (last >= 0) {
          ASSERT_EQ(feed(mask_of(last)).face, last);
        }
        FaceEstimate e;
        for (int i = 0; i < kDebounce; ++i) e = feed_snapshot(partial(c, known));
        const FaceDecision d = decide_face(c, known, last);
        const FaceStatus expected = d.evidence == FaceEvidence::kFace ? FaceStatus::kOnFace
                                    : d.face == kNoFace               ? FaceStatus::kUnknown
                                                                      : FaceStatus::kHolding;
        ASSERT_EQ(e, (FaceEstimate{d.face, expected}))
            << "strut " << s << " pattern " << c << " last " << last;
      }
    }
  }
}

// A strut that stays missing does not restart the debounce: its bits are not part of the sample,
// whatever they were left at. The face is named and stays supported past the hold timeout.
TEST_F(FaceEstimatorTest, AMissingStrutDoesNotResetTheDebounce) {
  for (int s = 0; s < topo::kRods; ++s) {
    const unsigned known = known_without(s);
    const unsigned unknown = kAllNodesMask & ~known;
    for (int f = 0; f < topo::kFaces; ++f) {
      SCOPED_TRACE(testing::Message() << "strut " << s << " face " << f);
      est = FaceEstimator{FaceEstimatorConfig{kDebounce, kHold_us}};
      ASSERT_EQ(feed(mask_of(f)).face, f);
      // The strut goes missing: a new sample, debounced afresh, while the face is held.
      for (int i = 0; i < kDebounce - 1; ++i) {
        ASSERT_EQ(feed_snapshot(partial(mask_of(f) | spread(i, unknown), known)),
                  (FaceEstimate{f, FaceStatus::kHolding}));
      }
      for (int i = 0; i < 2 * static_cast<int>(kHold_us / kCycle_us); ++i) {
        ASSERT_EQ(feed_snapshot(partial(mask_of(f) | spread(i + 1, unknown), known)),
                  (FaceEstimate{f, FaceStatus::kOnFace}))
            << "cycle " << i;
      }
      if (!twins_of(f, known).empty()) continue;
      est = FaceEstimator{FaceEstimatorConfig{kDebounce, kHold_us}};
      for (int i = 0; i < kDebounce - 1; ++i) {
        ASSERT_EQ(feed_snapshot(partial(mask_of(f) | spread(i, unknown), known)).face, kNoFace);
      }
      ASSERT_EQ(feed_snapshot(partial(mask_of(f), known)), (FaceEstimate{f, FaceStatus::kOnFace}))
          << "from nothing, after the debounce";
    }
  }
}

// A flop with one strut missing, every face, edge and missing strut: the estimate is only ever the
// old or the new face, and the new one once it has landed (pivoting shorter than the hold time).
// Pivoting on an edge whose far apex is on the missing strut already looks like having landed, so
// the new face may come early. The one flop it cannot see is between the twins (across their
// non-cable side, never a flop edge).
TEST_F(FaceEstimatorTest, FlopWithAStrutMissingEndsOnTheNewFace) {
  int invisible = 0;
  for (int s = 0; s < topo::kRods; ++s) {
    const unsigned known = known_without(s);
    for (int from = 0; from < topo::kFaces; ++from) {
      for (int slot = 0; slot < 3; ++slot) {
        est = FaceEstimator{FaceEstimatorConfig{kDebounce, kHold_us}};
        const topo::Edge e = topo::kFaceList[from].edge(slot);
        int to = kNoFace;
        for (int f = 0; f < topo::kFaces; ++f) {
          if (f != from && topo::kFaceList[f].has(e.a) && topo::kFaceList[f].has(e.b)) to = f;
        }
        SCOPED_TRACE(testing::Message() << "strut " << s << " from " << from << " to " << to);
        ASSERT_EQ(feed(mask_of(from)).face, from);
        const auto step = [&](unsigned contacts, int n) {
          FaceEstimate now;
          for (int i = 0; i < n; ++i) {
            now = feed_snapshot(partial(contacts, known));
            EXPECT_TRUE(now.face == from || now.face == to) << now.face;
          }
          return now;
        };
        ASSERT_EQ(step(mask_of(from), kDebounce).face, from);
        // Within the hold time: a pivot the known bits cannot tell from "neither face" is held.
        step((1u << e.a) | (1u << e.b), 12);
        step(1u << e.a, 3);
        const FaceEstimate landed = step(mask_of(to), kDebounce);
        if ((mask_of(from) & known) == (mask_of(to) & known)) {
          ++invisible;
          EXPECT_FALSE(topo::is_cable(e.a, e.b));
          EXPECT_EQ(landed, (FaceEstimate{from, FaceStatus::kOnFace}));
          continue;
        }
        EXPECT_EQ(landed, (FaceEstimate{to, FaceStatus::kOnFace}));
      }
    }
  }
  EXPECT_EQ(invisible, 2 * topo::kRods) << "the twins, both ways, for each missing strut";
}

// Stale data that names no face (pivoting on an edge of face 3 whose two apexes are known and up,
// a strut elsewhere missing) holds the face for the hold time, then unknown; a strut going missing
// restarts the debounce.
TEST_F(FaceEstimatorTest, UndeterminedStaleDataHoldsThenUnknownAndRestartsTheDebounce) {
  const int face = 3;
  const topo::Edge e = topo::kFaceList[face].edge(0);
  unsigned apexes = mask_of(face);
  for (int f = 0; f < topo::kFaces; ++f) {
    if (topo::kFaceList[f].has(e.a) && topo::kFaceList[f].has(e.b)) apexes |= mask_of(f);
  }
  int missing = -1;
  for (int r = 0; r < topo::kRods && missing < 0; ++r) {
    if ((apexes & strut_node_mask(r)) == 0) missing = r;
  }
  ASSERT_GE(missing, 0);
  const ContactSnapshot stale = partial((1u << e.a) | (1u << e.b), known_without(missing));
  ASSERT_EQ(decide_face(stale.contacts, stale.known, face).evidence, FaceEvidence::kNone);

  ASSERT_EQ(feed(mask_of(face)).face, face);
  EXPECT_EQ(feed_snapshot(stale), (FaceEstimate{face, FaceStatus::kHolding}));
  // A new face seen twice, then a stale sample, then once more: the count restarted.
  const int other = 12;
  feed(mask_of(other), 2);
  feed_snapshot(stale);
  EXPECT_EQ(feed(mask_of(other), 1).face, face);
  EXPECT_EQ(feed(mask_of(other), 2).face, other);
  const std::uint64_t supported = now_us;
  while (now_us + kCycle_us - supported <= kHold_us) {
    ASSERT_EQ(feed_snapshot(stale), (FaceEstimate{other, FaceStatus::kHolding}));
  }
  EXPECT_EQ(feed_snapshot(stale), (FaceEstimate{kNoFace, FaceStatus::kUnknown}));
  EXPECT_EQ(feed_snapshot(partial(0, 0)), (FaceEstimate{kNoFace, FaceStatus::kUnknown}))
      << "nothing known is no evidence";
}

}  // namespace
}  // namespace sb::fw
