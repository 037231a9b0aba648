// Proves pooling: F(s,.) permutes the muscles, is the identity on the canonical states, comes from
// the symmetry carrying the canonical state onto s, and a pool applied through F to a rotated or
// reflected robot commands exactly the rotated or reflected lengths. Also the pool record format
// and its validation.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <set>
#include <vector>

#include "firmware/control/agents.hpp"
#include "firmware/control/pool.hpp"
#include "hal/crc32.hpp"
#include "hal/policy_store.hpp"

namespace sb::fw {
namespace {

using pool::kFlopStateList;
using pool::kFlopStates;
using topo::kCables;
using topo::kSymmetries;
using topo::kSymmetryList;

// 48 distinct in-range lengths, so equal targets mean equal roles.
PoolTargets distinct_targets() {
  PoolTargets t{};
  for (int k = 0; k < pool::kCanonicalStates; ++k) {
    for (int r = 0; r < kCables; ++r)
      t[k][r] = 0.65f + 0.009f * static_cast<float>(k * kCables + r);
  }
  return t;
}

// The state h(s): the image of s's face and flop edge under symmetry h.
int image_state(const topo::Symmetry& h, int s) {
  const pool::FlopState st = kFlopStateList[s];
  const topo::Face& f = topo::kFaceList[st.face];
  const int face = topo::face_index_of(h.node[f.nodes[0]], h.node[f.nodes[1]], h.node[f.nodes[2]]);
  const topo::Edge e = f.edge(st.edge_slot);
  const topo::Edge he = topo::make_edge(h.node[e.a], h.node[e.b]);
  for (int slot = 0; slot < 3; ++slot) {
    if (topo::kFaceList[face].edge(slot) == he) return pool::flop_state_index(face, slot);
  }
  return -1;
}

TEST(Crc32, MatchesTheStandardCheckValue) {
  constexpr std::array<std::uint8_t, 9> kCheck{'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  static_assert(crc32(kCheck) == 0xCBF43926u);
  EXPECT_EQ(crc32(kCheck), 0xCBF43926u);
}

TEST(Pooling, RoleTableIsAPermutationForEveryState) {
  for (int s = 0; s < kFlopStates; ++s) {
    std::set<int> roles;
    for (int i = 0; i < kCables; ++i) roles.insert(pool::role_of(s, i));
    EXPECT_EQ(roles.size(), 24u) << "state " << s;
    EXPECT_EQ(*roles.begin(), 0);
    EXPECT_EQ(*roles.rbegin(), 23);
  }
}

TEST(Pooling, IdentityOnTheCanonicalStates) {
  for (topo::FaceKind kind : {topo::FaceKind::kClosed, topo::FaceKind::kOpen}) {
    const int s = pool::canonical_state(kind);
    ASSERT_GE(s, 0);
    EXPECT_EQ(pool::kind_of_state(s), kind);
    for (int i = 0; i < kCables; ++i) EXPECT_EQ(pool::role_of(s, i), i);
  }
  // 24 states of each kind, each reached from its canonical state.
  int closed = 0;
  for (int s = 0; s < kFlopStates; ++s) closed += pool::kind_of_state(s) == topo::FaceKind::kClosed;
  EXPECT_EQ(closed, 24);
}

TEST(Pooling, TheStateSymmetryCarriesTheCanonicalFaceAndEdgeAndPreservesCables) {
  for (int s = 0; s < kFlopStates; ++s) {
    const topo::Symmetry& g = kSymmetryList[pool::kStateSymmetry[s]];
    const int canonical = pool::canonical_state(pool::kind_of_state(s));
    EXPECT_EQ(image_state(g, canonical), s) << "state " << s;
    for (int c = 0; c < kCables; ++c) {
      const topo::Edge e = topo::kCableEdges[c];
      EXPECT_EQ(g.cable[c], topo::cable_index(g.node[e.a], g.node[e.b]));
      EXPECT_GE(g.cable[c], 0);
      // F(s, g(c)) = c: the muscle that sits where canonical cable c was plays role c.
      EXPECT_EQ(pool::role_of(s, g.cable[c]), c);
    }
    // No other symmetry does it.
    int reaching = 0;
    for (const topo::Symmetry& h : kSymmetryList) reaching += image_state(h, canonical) == s;
    EXPECT_EQ(reaching, 1) << "state " << s;
  }
}

// For every symmetry h and state s: in state h(s) cable h(c) is told what cable c is told in s.
TEST(Pooling, APoolThroughFCommandsTheRotatedOrReflectedLengths) {
  const RestLengthLimits limits{};
  const Pool p = make_pool(1, distinct_targets());
  for (int k = 0; k < kSymmetries; ++k) {
    const topo::Symmetry& h = kSymmetryList[k];
    for (int s = 0; s < kFlopStates; ++s) {
      const int hs = image_state(h, s);
      ASSERT_GE(hs, 0);
      EXPECT_EQ(pool::kind_of_state(hs), pool::kind_of_state(s));
      for (int c = 0; c < kCables; ++c) {
        EXPECT_EQ(agent_target_m(p, hs, h.cable[c], limits), agent_target_m(p, s, c, limits))
            << "symmetry " << k << " state " << s << " cable " << c;
      }
    }
  }
}

TEST(Agents, CommandThePooledRoleWithinTheLimits) {
  const RestLengthLimits limits{0.6f, 1.1f};
  PoolTargets t = distinct_targets();
  t[0][5] = 0.2f;
  t[0][6] = 1.9f;
  const Pool p = make_pool(3, t);
  const int s = 17;
  const int kind = static_cast<int>(pool::kind_of_state(s));
  for (int i = 0; i < kCables; ++i) {
    const float want = p.targets_m[kind][pool::role_of(s, i)];
    const float got = agent_target_m(p, s, i, limits);
    EXPECT_GE(got, limits.min_m);
    EXPECT_LE(got, limits.max_m);
    if (want >= limits.min_m && want <= limits.max_m) {
      EXPECT_EQ(got, want);
    }
  }
  for (int strut = 0; strut < topo::kRods; ++strut) {
    const StrutTargets st = strut_targets_m(p, s, strut, limits);
    for (int m = 0; m < topo::kMusclesPerStrut; ++m) {
      EXPECT_EQ(st[m], agent_target_m(p, s, topo::kStrutMuscles[strut][m], limits));
    }
  }
  EXPECT_EQ(clamp_rest_length(NAN, limits), limits.min_m);
}

class PoolRecord : public testing::Test {
 protected:
  void SetUp() override {
    pool = make_pool(0xA1B2C3D4u, distinct_targets());
    ASSERT_EQ(serialize_pool(pool, bytes), kPoolRecordBytes);
  }
  PoolError parse(std::span<const std::uint8_t> b) {
    out = Pool{};
    out.version = 77;
    return parse_pool(b, RestLengthLimits{}, out);
  }
  void reseal() {
    const std::uint32_t crc = crc32(std::span<const std::uint8_t>(bytes).first(kPoolCrcOffset));
    for (int i = 0; i < 4; ++i)
      bytes[kPoolCrcOffset + i] = static_cast<std::uint8_t>(crc >> (8 * i));
  }

  Pool pool;
  Pool out;
  std::array<std::uint8_t, kPoolRecordBytes> bytes{};
};

TEST_F(PoolRecord, RoundTripsExactlyAndFitsASlot) {
  static_assert(kPoolRecordBytes <= hal::kPolicySlotBytes);
  ASSERT_EQ(parse(bytes), PoolError::kOk);
  EXPECT_EQ(out.version, pool.version);
  EXPECT_EQ(out.crc32, pool.crc32);
  EXPECT_EQ(out.targets_m, pool.targets_m);
  EXPECT_EQ(out.crc32, crc32(std::span<const std::uint8_t>(bytes).subspan(12, 96)))
      << "the pool CRC is the CRC of the target bytes";
  EXPECT_EQ(bytes[0], 'S');
  EXPECT_EQ(bytes[3], 'L');
  EXPECT_EQ(bytes[12] | (bytes[13] << 8), 6500) << "first target, 0.65 m in 0.1 mm";
  // make_pool is idempotent: its targets are already on the record's grid.
  EXPECT_EQ(make_pool(1, pool.targets_m).targets_m, pool.targets_m);
}

TEST_F(PoolRecord, EverySingleBitFlipIsRejected) {
  for (std::size_t bit = 0; bit < 8 * kPoolRecordBytes; ++bit) {
    bytes[bit / 8] ^= static_cast<std::uint8_t>(1u << (bit % 8));
    EXPECT_NE(parse(bytes), PoolError::kOk) << "bit " << bit;
    EXPECT_EQ(out.version, 77u) << "a rejected record leaves the output alone";
    bytes[bit / 8] ^= static_cast<std::uint8_t>(1u << (bit % 8));
  }
  EXPECT_EQ(parse(bytes), PoolError::kOk);
}

TEST_F(PoolRecord, RejectionsSayWhy) {
  EXPECT_EQ(parse({}), PoolError::kEmpty);
  EXPECT_EQ(parse(std::span<const std::uint8_t>(bytes).first(kPoolRecordBytes - 1)),
            PoolError::kTruncated);
  bytes[0] = 'X';
  EXPECT_EQ(parse(bytes), PoolError::kBadMagic);
  bytes[0] = 'S';
  bytes[4] = 3;
  reseal();
  EXPECT_EQ(parse(bytes), PoolError::kBadFormat) << "unknown format version";
  bytes[4] = 2;
  bytes[6] = 47;
  reseal();
  EXPECT_EQ(parse(bytes), PoolError::kBadFormat) << "wrong target count";
  bytes[6] = 48;
  reseal();
  ASSERT_EQ(parse(bytes), PoolError::kOk);
  bytes[20] ^= 0x10;
  EXPECT_EQ(parse(bytes), PoolError::kBadCrc);
  bytes[20] ^= 0x10;
  // 0.5 m, correctly sealed: the CRC is fine, the value is not.
  bytes[12] = 5000 & 0xFF;
  bytes[13] = 5000 >> 8;
  reseal();
  EXPECT_EQ(parse(bytes), PoolError::kOutOfRange);
  bytes[12] = 11001 & 0xFF;
  bytes[13] = 11001 >> 8;
  reseal();
  EXPECT_EQ(parse(bytes), PoolError::kOutOfRange);
  EXPECT_EQ(serialize_pool(pool, std::span<std::uint8_t>(bytes).first(kPoolRecordBytes - 1)), 0u);
  EXPECT_STREQ(to_string(PoolError::kBadCrc), "bad CRC");
}

TEST_F(PoolRecord, LimitsComeFromTheConfig) {
  ASSERT_EQ(parse(bytes), PoolError::kOk);
  const RestLengthLimits narrow{0.7f, 1.0f};
  Pool p;
  EXPECT_EQ(parse_pool(bytes, narrow, p), PoolError::kOutOfRange);
}

}  // namespace
}  // namespace sb::fw
