#pragma once
// The 24 symmetries of the structure: the signed permutations of the axes that map the node set
// onto itself (the cyclic axis permutations with any signs: rotations and reflections).
#include <array>

#include "firmware/topology/faces.hpp"

namespace sb::topo {

inline constexpr int kSymmetries = 24;

struct Symmetry {
  std::array<int, 3> axis_of{0, 1, 2};  // output axis k takes input axis axis_of[k] ...
  std::array<int, 3> sign{1, 1, 1};     // ... multiplied by sign[k]
  std::array<int, kNodes> node{};       // node permutation
  std::array<int, kCables> cable{};     // induced cable permutation
  int determinant = 1;                  // +1 rotation, -1 reflection

  constexpr IVec3 apply(IVec3 v) const {
    return {sign[0] * v[axis_of[0]], sign[1] * v[axis_of[1]], sign[2] * v[axis_of[2]]};
  }
};

constexpr int permutation_parity(const std::array<int, 3>& p) {
  int inversions = 0;
  for (int i = 0; i < 3; ++i) {
    for (int j = i + 1; j < 3; ++j) inversions += (p[i] > p[j]) ? 1 : 0;
  }
  return (inversions % 2 == 0) ? 1 : -1;
}

constexpr std::array<Symmetry, kSymmetries> make_symmetries() {
  constexpr std::array<std::array<int, 3>, 6> kAxisPermutations{
      {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}}};
  std::array<Symmetry, kSymmetries> out{};
  int count = 0;
  for (const auto& perm : kAxisPermutations) {
    for (int signs = 0; signs < 8; ++signs) {
      Symmetry g;
      g.axis_of = perm;
      g.sign = {(signs & 1) ? -1 : 1, (signs & 2) ? -1 : 1, (signs & 4) ? -1 : 1};
      bool maps_nodes = true;
      for (int n = 0; n < kNodes && maps_nodes; ++n) {
        g.node[n] = node_index_of(g.apply(kNodePositionsQ[n]));
        maps_nodes = g.node[n] >= 0;
      }
      if (!maps_nodes) continue;
      for (int c = 0; c < kCables; ++c) {
        g.cable[c] = cable_index(g.node[kCableEdges[c].a], g.node[kCableEdges[c].b]);
        if (g.cable[c] < 0) derivation_failed("a node symmetry that does not preserve cables");
      }
      g.determinant = permutation_parity(perm) * g.sign[0] * g.sign[1] * g.sign[2];
      if (count < kSymmetries) out[count] = g;
      ++count;
    }
  }
  if (count != kSymmetries) derivation_failed("the node set does not have 24 symmetries");
  return out;
}

inline constexpr std::array<Symmetry, kSymmetries> kSymmetryList = make_symmetries();

constexpr int identity_symmetry() {
  for (int k = 0; k < kSymmetries; ++k) {
    bool id = true;
    for (int n = 0; n < kNodes; ++n) id = id && kSymmetryList[k].node[n] == n;
    if (id) return k;
  }
  return -1;
}

// Index of g^-1 in kSymmetryList.
constexpr int inverse_symmetry(int k) {
  for (int j = 0; j < kSymmetries; ++j) {
    bool inverse = true;
    for (int n = 0; n < kNodes; ++n)
      inverse = inverse && kSymmetryList[j].node[kSymmetryList[k].node[n]] == n;
    if (inverse) return j;
  }
  return -1;
}

}  // namespace sb::topo
