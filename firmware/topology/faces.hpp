#pragma once
// The 20 faces of the icosahedron: the triangles of its surface-edge graph.
//
// A closed face has three cable sides (the paper's equilateral ABC). An open face has two cables
// and one non-cable side (the paper's isosceles DEF); its nodes are stored as D, E, F with E the
// apex, so DF is the non-cable side and never a flop edge.
#include <array>

#include "firmware/topology/edges.hpp"

namespace sb::topo {

inline constexpr int kClosedFaces = 8;
inline constexpr int kOpenFaces = 12;

enum class FaceKind : unsigned char { kClosed = 0, kOpen = 1 };

// A closed face flops over any of its three edges, an open one over its two cable edges.
inline constexpr int kMaxFlopEdges = 3;

struct Face {
  // Counter-clockwise seen from outside the robot, so (n1-n0)x(n2-n0) is the outward normal.
  std::array<int, 3> nodes{-1, -1, -1};
  FaceKind kind = FaceKind::kClosed;
  constexpr bool has(int node) const {
    return nodes[0] == node || nodes[1] == node || nodes[2] == node;
  }
  // Edge slot k joins nodes[k] and nodes[(k+1)%3]. Open faces: slot 0 = DE, 1 = EF, 2 = FD.
  constexpr Edge edge(int slot) const { return make_edge(nodes[slot], nodes[(slot + 1) % 3]); }
  constexpr int flop_edge_count() const { return kind == FaceKind::kClosed ? kMaxFlopEdges : 2; }
  constexpr IVec3 centroid_x3() const {
    return kNodePositionsQ[nodes[0]] + kNodePositionsQ[nodes[1]] + kNodePositionsQ[nodes[2]];
  }
  constexpr IVec3 normal() const {
    const IVec3 a = kNodePositionsQ[nodes[0]];
    return cross(kNodePositionsQ[nodes[1]] - a, kNodePositionsQ[nodes[2]] - a);
  }
  // Direction from the face centroid to the midpoint of edge `slot`, scaled by 6 to stay integral.
  constexpr IVec3 edge_outward_x6(int slot) const {
    const IVec3 a = kNodePositionsQ[nodes[slot]];
    const IVec3 b = kNodePositionsQ[nodes[(slot + 1) % 3]];
    const IVec3 c = kNodePositionsQ[nodes[(slot + 2) % 3]];
    return a + b - 2 * c;
  }
};

constexpr Face orient_outward(Face f) {
  if (dot(f.normal(), f.centroid_x3()) < 0) {
    const int t = f.nodes[1];
    f.nodes[1] = f.nodes[2];
    f.nodes[2] = t;
  }
  return f;
}

// Rotates an open face's nodes so that the apex (the node on both cables) is in the middle while
// keeping the counter-clockwise order.
constexpr Face put_apex_in_middle(Face f) {
  for (int r = 0; r < 3; ++r) {
    if (is_non_cable_edge(f.nodes[0], f.nodes[2])) return f;
    f.nodes = {f.nodes[1], f.nodes[2], f.nodes[0]};
  }
  derivation_failed("open face without a non-cable side");
  return f;
}

constexpr std::array<Face, kFaces> make_faces() {
  std::array<Face, kFaces> out{};
  int count = 0;
  for (int a = 0; a < kNodes; ++a) {
    for (int b = a + 1; b < kNodes; ++b) {
      if (!is_surface_edge(a, b)) continue;
      for (int c = b + 1; c < kNodes; ++c) {
        if (!is_surface_edge(a, c) || !is_surface_edge(b, c)) continue;
        Face f;
        f.nodes = {a, b, c};
        const int cables = int(is_cable(a, b)) + int(is_cable(b, c)) + int(is_cable(a, c));
        if (cables == 3) {
          f.kind = FaceKind::kClosed;
        } else if (cables == 2) {
          f.kind = FaceKind::kOpen;
        } else {
          derivation_failed("a triangle with fewer than two cables");
        }
        f = orient_outward(f);
        if (f.kind == FaceKind::kOpen) f = put_apex_in_middle(f);
        if (count < kFaces) out[count] = f;
        ++count;
      }
    }
  }
  if (count != kFaces) derivation_failed("the surface graph does not have 20 triangles");
  return out;
}

inline constexpr std::array<Face, kFaces> kFaceList = make_faces();

constexpr int count_faces(FaceKind kind) {
  int n = 0;
  for (const Face& f : kFaceList) n += (f.kind == kind) ? 1 : 0;
  return n;
}
static_assert(count_faces(FaceKind::kClosed) == kClosedFaces);
static_assert(count_faces(FaceKind::kOpen) == kOpenFaces);

// Face with exactly these three nodes (any order), or -1.
constexpr int face_index_of(int n0, int n1, int n2) {
  for (int f = 0; f < kFaces; ++f) {
    const Face& face = kFaceList[f];
    if (face.has(n0) && face.has(n1) && face.has(n2) && n0 != n1 && n1 != n2 && n0 != n2) return f;
  }
  return -1;
}

// Bit mask of a face's three nodes, in the 12-bit contact-state layout (bit n = node n).
constexpr unsigned face_node_mask(int face) {
  const Face& f = kFaceList[face];
  return (1u << f.nodes[0]) | (1u << f.nodes[1]) | (1u << f.nodes[2]);
}

}  // namespace sb::topo
