#pragma once
// The 48 flop states s = (base face, flop edge): 8 closed faces x 3 edges and 12 open faces x their
// 2 cable edges. The canonical states are the first closed face over its first edge (the paper's
// ABC,AB) and the first open face over DE.
#include <array>

#include "firmware/topology/faces.hpp"

namespace sb::pool {

using topo::FaceKind;

inline constexpr int kFlopStates = 48;
inline constexpr int kCanonicalStates = 2;  // index = FaceKind: 0 closed (ABC,AB), 1 open (DEF,DE)

struct FlopState {
  int face = -1;
  int edge_slot = -1;  // see topo::Face::edge
  constexpr bool operator==(const FlopState&) const = default;
};

constexpr std::array<FlopState, kFlopStates> make_flop_states() {
  std::array<FlopState, kFlopStates> out{};
  int count = 0;
  for (int f = 0; f < topo::kFaces; ++f) {
    for (int slot = 0; slot < topo::kFaceList[f].flop_edge_count(); ++slot) {
      if (count < kFlopStates) out[count] = FlopState{f, slot};
      ++count;
    }
  }
  if (count != kFlopStates) topo::derivation_failed("there are not 48 flop states");
  return out;
}
inline constexpr std::array<FlopState, kFlopStates> kFlopStateList = make_flop_states();

constexpr int flop_state_index(int face, int edge_slot) {
  for (int s = 0; s < kFlopStates; ++s) {
    if (kFlopStateList[s] == FlopState{face, edge_slot}) return s;
  }
  return -1;
}

constexpr FaceKind kind_of_state(int s) {
  return topo::kFaceList[kFlopStateList[s].face].kind;
}

constexpr int first_face_of_kind(FaceKind kind) {
  for (int f = 0; f < topo::kFaces; ++f) {
    if (topo::kFaceList[f].kind == kind) return f;
  }
  return -1;
}

constexpr int canonical_state(FaceKind kind) {
  return flop_state_index(first_face_of_kind(kind), 0);
}

}  // namespace sb::pool
