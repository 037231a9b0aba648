// Proves the flop-edge choice on constructed goals for every face: each eligible edge's own
// outward direction picks it, open faces never flop over DF, ties resolve to the lower slot.
#include <gtest/gtest.h>

#include <cmath>

#include "firmware/control/flop_edge.hpp"

namespace sb::fw {
namespace {

Vec3f outward(int face, int slot) {
  return to_vec3f(topo::kFaceList[face].edge_outward_x6(slot));
}
Vec3f normal(int face) {
  return to_vec3f(topo::kFaceList[face].normal());
}

TEST(FlopEdge, GoalAlongAnEligibleEdgesOutwardPicksThatEdgeOnEveryFace) {
  for (int f = 0; f < topo::kFaces; ++f) {
    const topo::Face& face = topo::kFaceList[f];
    for (int slot = 0; slot < face.flop_edge_count(); ++slot) {
      const Vec3f g = outward(f, slot);
      EXPECT_EQ(choose_flop_slot(f, g), slot) << "face " << f;
      EXPECT_EQ(choose_flop_state(f, g), pool::flop_state_index(f, slot));
      // The goal's component along the face normal does not matter, nor does its length.
      EXPECT_EQ(choose_flop_slot(f, 0.01f * g + 0.7f * normal(f)), slot) << "face " << f;
      EXPECT_EQ(choose_flop_slot(f, 0.01f * g - 0.7f * normal(f)), slot) << "face " << f;
    }
  }
}

TEST(FlopEdge, OpenFaceGoalOverTheNonCableSideGoesToDeDeterministically) {
  for (int f = 0; f < topo::kFaces; ++f) {
    if (topo::kFaceList[f].kind != topo::FaceKind::kOpen) continue;
    const Vec3f over_df = outward(f, 2);
    // DE and EF are mirror images about the DF axis: an exact tie, won by the lower slot.
    EXPECT_EQ(choose_flop_slot(f, over_df), 0) << "face " << f;
    for (int i = 0; i < 5; ++i) EXPECT_EQ(choose_flop_slot(f, over_df), 0);
    // A little off the tie, the nearer cable edge wins.
    EXPECT_EQ(choose_flop_slot(f, over_df + 0.05f * outward(f, 1)), 1) << "face " << f;
    EXPECT_EQ(choose_flop_slot(f, over_df + 0.05f * outward(f, 0)), 0) << "face " << f;
  }
}

TEST(FlopEdge, ClosedFaceGoalTowardAVertexTiesToTheLowerSlot) {
  for (int f = 0; f < topo::kFaces; ++f) {
    if (topo::kFaceList[f].kind != topo::FaceKind::kClosed) continue;
    // Toward vertex k: equally between the two edges meeting there, slots k-1 and k.
    for (int k = 0; k < 3; ++k) {
      const Vec3f toward_vertex = -1.0f * outward(f, (k + 1) % 3);
      const int a = (k + 2) % 3;
      const int b = k;
      EXPECT_EQ(choose_flop_slot(f, toward_vertex), std::min(a, b)) << "face " << f;
    }
  }
}

// Sweeping the goal around the face plane, the chosen edge is the brute-force angular nearest.
TEST(FlopEdge, SweepMatchesTheNearestOutwardDirection) {
  for (int f = 0; f < topo::kFaces; ++f) {
    const topo::Face& face = topo::kFaceList[f];
    const Vec3f u = outward(f, 0);
    const Vec3f n = normal(f);
    const Vec3f v{n.y * u.z - n.z * u.y, n.z * u.x - n.x * u.z, n.x * u.y - n.y * u.x};
    for (int deg = 0; deg < 360; ++deg) {
      const double a = deg * M_PI / 180.0 + 0.0123;  // off the exact ties
      const Vec3f g = static_cast<float>(std::cos(a)) * ((1.0f / norm(u)) * u) +
                      static_cast<float>(std::sin(a)) * ((1.0f / norm(v)) * v);
      int best = -1;
      double best_cos = -2.0;
      for (int s = 0; s < face.flop_edge_count(); ++s) {
        const Vec3f o = outward(f, s);
        const double c = dot(g, o) / (static_cast<double>(norm(g)) * norm(o));
        if (c > best_cos) {
          best_cos = c;
          best = s;
        }
      }
      EXPECT_EQ(choose_flop_slot(f, g), best) << "face " << f << " angle " << deg;
    }
  }
}

// The ranking recoveries walk: every eligible edge once, best first, each next one no closer to
// the goal than the one before; rank 0 is the single choice, and ranks wrap round.
TEST(FlopEdge, RankingListsEveryEligibleEdgeOnceFromTheClosestToTheGoal) {
  for (int f = 0; f < topo::kFaces; ++f) {
    const topo::Face& face = topo::kFaceList[f];
    for (int deg = 0; deg < 360; deg += 7) {
      const double a = deg * M_PI / 180.0 + 0.0123;
      const Vec3f g = static_cast<float>(std::cos(a)) * outward(f, 0) +
                      static_cast<float>(std::sin(a)) * outward(f, 1) + 0.3f * normal(f);
      const RankedSlots r = rank_flop_slots(f, g);
      ASSERT_EQ(r.count, face.flop_edge_count());
      EXPECT_EQ(r.slots[0], choose_flop_slot(f, g));
      unsigned seen = 0;
      double previous = 2.0;
      for (int k = 0; k < r.count; ++k) {
        seen |= 1u << r.slots[k];
        const Vec3f o = outward(f, r.slots[k]);
        const Vec3f in_plane = g - (dot(g, normal(f)) / dot(normal(f), normal(f))) * normal(f);
        const double c = dot(in_plane, o) / (static_cast<double>(norm(in_plane)) * norm(o));
        EXPECT_LE(c, previous + 1e-4) << "face " << f << " rank " << k;
        previous = c;
        EXPECT_EQ(choose_flop_state(f, g, k), pool::flop_state_index(f, r.slots[k]));
      }
      EXPECT_EQ(seen, (1u << face.flop_edge_count()) - 1u) << "face " << f;
      EXPECT_EQ(choose_flop_state(f, g, r.count), choose_flop_state(f, g, 0));
    }
  }
}

TEST(FlopEdge, NoDirectionInThePlaneMeansNoFlop) {
  for (int f = 0; f < topo::kFaces; ++f) {
    EXPECT_EQ(choose_flop_state(f, normal(f)), kNoFlopState);
    EXPECT_EQ(choose_flop_state(f, Vec3f{}), kNoFlopState);
    EXPECT_EQ(choose_flop_state(f, Vec3f{NAN, 0.0f, 1.0f}), kNoFlopState);
  }
  EXPECT_EQ(choose_flop_state(-1, Vec3f{1.0f, 0.0f, 0.0f}), kNoFlopState);
  EXPECT_EQ(choose_flop_state(topo::kFaces, Vec3f{1.0f, 0.0f, 0.0f}), kNoFlopState);
}

}  // namespace
}  // namespace sb::fw
