#pragma once
// Which endcap drives which cable. Every endcap carries two motors and has four cables, so the
// cables are oriented along an Euler circuit of the cable graph (every node then has exactly two
// outgoing cables); the motor of a cable sits in the endcap it leaves.
#include <array>

#include "firmware/topology/edges.hpp"

namespace sb::topo {

inline constexpr int kMusclesPerEndcap = 2;
inline constexpr int kMusclesPerStrut = 4;

constexpr std::array<int, kCables> make_cable_owner_node() {
  std::array<int, kCables> owner{};
  std::array<bool, kCables> used{};
  // Hierholzer's algorithm with an explicit stack, smallest cable index first, from node 0.
  std::array<int, kCables + 1> node_stack{};
  std::array<int, kCables + 1> via_cable{};
  int depth = 0;
  node_stack[0] = 0;
  via_cable[0] = -1;
  int assigned = 0;
  while (depth >= 0) {
    const int here = node_stack[depth];
    int next_cable = -1;
    for (int c = 0; c < kCables; ++c) {
      if (!used[c] && kCableEdges[c].has(here)) {
        next_cable = c;
        break;
      }
    }
    if (next_cable >= 0) {
      used[next_cable] = true;
      owner[next_cable] = here;
      ++assigned;
      const Edge e = kCableEdges[next_cable];
      ++depth;
      node_stack[depth] = (e.a == here) ? e.b : e.a;
      via_cable[depth] = next_cable;
    } else {
      --depth;
    }
  }
  if (assigned != kCables) derivation_failed("the cable graph is not connected");
  for (int n = 0; n < kNodes; ++n) {
    int out = 0;
    for (int c = 0; c < kCables; ++c) out += (owner[c] == n) ? 1 : 0;
    if (out != kMusclesPerEndcap) derivation_failed("an endcap does not drive exactly two cables");
  }
  return owner;
}

// Cable -> the endcap (node) whose motor drives it.
inline constexpr std::array<int, kCables> kCableOwnerNode = make_cable_owner_node();

constexpr int strut_of_cable(int cable) {
  return rod_of_node(kCableOwnerNode[cable]);
}

// Strut -> its four muscles (global cable indices), in increasing cable order.
constexpr std::array<std::array<int, kMusclesPerStrut>, kRods> make_strut_muscles() {
  std::array<std::array<int, kMusclesPerStrut>, kRods> out{};
  std::array<int, kRods> filled{};
  for (int c = 0; c < kCables; ++c) {
    const int s = strut_of_cable(c);
    if (filled[s] < kMusclesPerStrut) out[s][filled[s]] = c;
    ++filled[s];
  }
  for (int s = 0; s < kRods; ++s) {
    if (filled[s] != kMusclesPerStrut) derivation_failed("a strut does not own four muscles");
  }
  return out;
}
inline constexpr std::array<std::array<int, kMusclesPerStrut>, kRods> kStrutMuscles =
    make_strut_muscles();

}  // namespace sb::topo
