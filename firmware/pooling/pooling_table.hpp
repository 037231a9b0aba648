#pragma once
// The pooling function of the paper, F(s, i): the role muscle i plays in flop state s.
//
// For each flop state s there is exactly one symmetry g_s carrying the canonical state of its kind
// onto s (the symmetries act simply transitively on each kind's 24 states). A pool says what every
// cable does in the canonical state; in s, cable g_s(c) must do what c did, so muscle i plays role
// g_s^-1(i).
#include <array>
#include <cstdint>

#include "firmware/pooling/flop_states.hpp"
#include "firmware/topology/symmetries.hpp"

namespace sb::pool {

constexpr bool same_node_set(const std::array<int, 3>& a, const std::array<int, 3>& b) {
  for (int x : a) {
    if (x != b[0] && x != b[1] && x != b[2]) return false;
  }
  return true;
}

constexpr bool maps_state(const topo::Symmetry& g, int from_state, int to_state) {
  const FlopState from = kFlopStateList[from_state];
  const FlopState to = kFlopStateList[to_state];
  const topo::Face& ff = topo::kFaceList[from.face];
  const topo::Face& tf = topo::kFaceList[to.face];
  const std::array<int, 3> image{g.node[ff.nodes[0]], g.node[ff.nodes[1]], g.node[ff.nodes[2]]};
  if (!same_node_set(image, tf.nodes)) return false;
  const topo::Edge fe = ff.edge(from.edge_slot);
  return topo::make_edge(g.node[fe.a], g.node[fe.b]) == tf.edge(to.edge_slot);
}

// Index into topo::kSymmetryList of g_s, for every state.
constexpr std::array<int, kFlopStates> make_state_symmetries() {
  std::array<int, kFlopStates> out{};
  for (int s = 0; s < kFlopStates; ++s) {
    const int canonical = canonical_state(kind_of_state(s));
    int found = 0;
    for (int k = 0; k < topo::kSymmetries; ++k) {
      if (maps_state(topo::kSymmetryList[k], canonical, s)) {
        out[s] = k;
        ++found;
      }
    }
    if (found != 1) topo::derivation_failed("a flop state is not reached by exactly one symmetry");
  }
  return out;
}
inline constexpr std::array<int, kFlopStates> kStateSymmetry = make_state_symmetries();

using RoleTable = std::array<std::array<std::uint8_t, topo::kCables>, kFlopStates>;

constexpr RoleTable make_role_table() {
  RoleTable out{};
  for (int s = 0; s < kFlopStates; ++s) {
    const topo::Symmetry& inverse = topo::kSymmetryList[topo::inverse_symmetry(kStateSymmetry[s])];
    for (int i = 0; i < topo::kCables; ++i) out[s][i] = static_cast<std::uint8_t>(inverse.cable[i]);
  }
  return out;
}

// F(s, i) = kRoleOf[s][i].
inline constexpr RoleTable kRoleOf = make_role_table();

constexpr int role_of(int state, int muscle) {
  return kRoleOf[state][muscle];
}

}  // namespace sb::pool
