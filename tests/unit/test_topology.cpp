// Proves the derived topology is SUPERball's: counts, face kinds, symmetry group, ownership.
#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "firmware/topology/ownership.hpp"
#include "firmware/topology/symmetries.hpp"

namespace sb::topo {
namespace {

TEST(Topology, NodesAreTwelveDistinctRodEnds) {
  std::set<std::array<int, 3>> seen;
  for (int n = 0; n < kNodes; ++n) {
    const IVec3 p = kNodePositionsQ[n];
    seen.insert({p.x, p.y, p.z});
    EXPECT_EQ(distance2_q(n, other_end(n)), kRodLength2Q) << "node " << n;
  }
  EXPECT_EQ(seen.size(), 12u);
}

TEST(Topology, EveryEndcapHasFourCablesAndOneNonCableNeighbour) {
  for (int n = 0; n < kNodes; ++n) {
    int cables = 0;
    int gaps = 0;
    for (int m = 0; m < kNodes; ++m) {
      cables += is_cable(n, m) ? 1 : 0;
      gaps += is_non_cable_edge(n, m) ? 1 : 0;
    }
    EXPECT_EQ(cables, 4) << "node " << n;
    EXPECT_EQ(gaps, 1) << "node " << n;
  }
  // No cable joins the two ends of one rod, and the non-cable edges join parallel rods.
  for (const Edge& e : kCableEdges) EXPECT_NE(rod_of_node(e.a), rod_of_node(e.b));
  for (const Edge& e : kNonCableEdgeList) {
    EXPECT_EQ(rod_axis(rod_of_node(e.a)), rod_axis(rod_of_node(e.b)));
  }
}

TEST(Topology, TwentyFacesEightClosedTwelveOpen) {
  int closed = 0;
  int open = 0;
  std::set<unsigned> masks;
  for (int f = 0; f < kFaces; ++f) {
    const Face& face = kFaceList[f];
    masks.insert(face_node_mask(f));
    EXPECT_GT(dot(face.normal(), face.centroid_x3()), 0) << "face " << f << " not outward";
    if (face.kind == FaceKind::kClosed) {
      ++closed;
      for (int k = 0; k < 3; ++k) EXPECT_TRUE(is_cable(face.edge(k).a, face.edge(k).b));
    } else {
      ++open;
      EXPECT_TRUE(is_cable(face.nodes[0], face.nodes[1])) << "DE must be a cable";
      EXPECT_TRUE(is_cable(face.nodes[1], face.nodes[2])) << "EF must be a cable";
      EXPECT_TRUE(is_non_cable_edge(face.nodes[2], face.nodes[0])) << "DF must be the gap";
    }
  }
  EXPECT_EQ(closed, 8);
  EXPECT_EQ(open, 12);
  EXPECT_EQ(masks.size(), 20u);
}

TEST(Topology, SurfaceIsClosedEveryEdgeOnTwoFaces) {
  // Euler: 12 - 30 + 20 = 2, and each of the 30 surface edges borders exactly two faces.
  auto faces_on = [](int a, int b) {
    int n = 0;
    for (const Face& f : kFaceList) n += (f.has(a) && f.has(b)) ? 1 : 0;
    return n;
  };
  for (const Edge& e : kCableEdges) EXPECT_EQ(faces_on(e.a, e.b), 2);
  for (const Edge& e : kNonCableEdgeList) EXPECT_EQ(faces_on(e.a, e.b), 2);
}

TEST(Symmetries, FormAGroupOfTwelveRotationsAndTwelveReflections) {
  int rotations = 0;
  for (const Symmetry& g : kSymmetryList) rotations += g.determinant == 1 ? 1 : 0;
  EXPECT_EQ(rotations, 12);
  ASSERT_GE(identity_symmetry(), 0);
  auto find = [](const std::array<int, kNodes>& perm) {
    for (int k = 0; k < kSymmetries; ++k) {
      if (kSymmetryList[k].node == perm) return k;
    }
    return -1;
  };
  for (const Symmetry& g : kSymmetryList) {
    for (const Symmetry& h : kSymmetryList) {
      std::array<int, kNodes> gh{};
      for (int n = 0; n < kNodes; ++n) gh[n] = g.node[h.node[n]];
      EXPECT_GE(find(gh), 0) << "not closed under composition";
    }
  }
  for (int k = 0; k < kSymmetries; ++k) EXPECT_GE(inverse_symmetry(k), 0);
}

TEST(Symmetries, PreserveRodsCablesAndFaces) {
  for (const Symmetry& g : kSymmetryList) {
    for (int n = 0; n < kNodes; ++n) {
      EXPECT_EQ(g.node[other_end(n)], other_end(g.node[n])) << "rods must map to rods";
      EXPECT_EQ(kNodePositionsQ[g.node[n]], g.apply(kNodePositionsQ[n]));
    }
    std::set<int> cable_images(g.cable.begin(), g.cable.end());
    EXPECT_EQ(cable_images.size(), 24u);
    for (const Face& f : kFaceList) {
      const int image = face_index_of(g.node[f.nodes[0]], g.node[f.nodes[1]], g.node[f.nodes[2]]);
      ASSERT_GE(image, 0);
      EXPECT_EQ(kFaceList[image].kind, f.kind);
    }
  }
}

TEST(Ownership, EveryCableOwnedOnceTwoPerEndcapFourPerStrut) {
  std::array<int, kNodes> per_node{};
  for (int c = 0; c < kCables; ++c) {
    const int owner = kCableOwnerNode[c];
    EXPECT_TRUE(kCableEdges[c].has(owner)) << "a cable's motor sits in one of its own endcaps";
    ++per_node[owner];
  }
  for (int n = 0; n < kNodes; ++n) EXPECT_EQ(per_node[n], 2);
  std::set<int> all;
  for (int s = 0; s < kRods; ++s) {
    for (int c : kStrutMuscles[s]) {
      EXPECT_EQ(strut_of_cable(c), s);
      all.insert(c);
    }
  }
  EXPECT_EQ(all.size(), 24u);
}

}  // namespace
}  // namespace sb::topo
