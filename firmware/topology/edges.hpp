#pragma once
// The 24 cables and the 6 non-cable edges, derived from node distances.
#include <array>

#include "firmware/topology/geometry.hpp"

namespace sb::topo {

struct Edge {
  int a = -1;  // lower node index
  int b = -1;  // higher node index
  constexpr bool operator==(const Edge&) const = default;
  constexpr bool has(int node) const { return a == node || b == node; }
};

constexpr Edge make_edge(int n0, int n1) {
  return n0 < n1 ? Edge{n0, n1} : Edge{n1, n0};
}

template <int N>
constexpr std::array<Edge, N> edges_at_distance2(int d2) {
  std::array<Edge, N> out{};
  int count = 0;
  for (int a = 0; a < kNodes; ++a) {
    for (int b = a + 1; b < kNodes; ++b) {
      if (distance2_q(a, b) == d2) {
        if (count < N) out[count] = Edge{a, b};
        ++count;
      }
    }
  }
  if (count != N) derivation_failed("edge count does not match the icosahedron");
  return out;
}

inline constexpr std::array<Edge, kCables> kCableEdges =
    edges_at_distance2<kCables>(kCableLength2Q);
inline constexpr std::array<Edge, kNonCableEdges> kNonCableEdgeList =
    edges_at_distance2<kNonCableEdges>(kNonCableLength2Q);

constexpr int cable_index(int n0, int n1) {
  const Edge e = make_edge(n0, n1);
  for (int c = 0; c < kCables; ++c) {
    if (kCableEdges[c] == e) return c;
  }
  return -1;
}
constexpr bool is_cable(int n0, int n1) {
  return cable_index(n0, n1) >= 0;
}
constexpr bool is_non_cable_edge(int n0, int n1) {
  return n0 != n1 && distance2_q(n0, n1) == kNonCableLength2Q;
}
// An edge of the icosahedron's surface: a cable or the gap between two parallel rod ends.
constexpr bool is_surface_edge(int n0, int n1) {
  return is_cable(n0, n1) || is_non_cable_edge(n0, n1);
}

}  // namespace sb::topo
