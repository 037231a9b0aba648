#pragma once
// Which face the robot stands on, given one (debounced, complete) 12-bit contact pattern and the
// face it stood on before. Defined for all 4096 patterns:
//
//   candidates = the faces all of whose nodes touch, if there is any such face;
//                otherwise the faces that contain every touching node.
//   1. no contact at all (airborne)                  -> no evidence; the caller holds the old face
//   2. the last face is a candidate                  -> keep it
//   3. exactly one candidate                         -> that face
//   4. the last face shares >= 2 touching nodes      -> keep it
//   5. otherwise                                     -> unknown
//
// Three touching nodes that form a face have that face as the only candidate, so they always name
// it. During a flop the robot pivots on an edge of the old face (two contacts, or one): the old
// face contains them, so it is kept until the robot lands on the new face's three nodes -- the
// paper's "considers itself at the same state until it lands on a different surface".
#include <cstdint>

#include "firmware/topology/faces.hpp"

namespace sb::fw {

inline constexpr int kNoFace = -1;

enum class FaceEvidence : std::uint8_t {
  kFace,     // the pattern supports `face`
  kNone,     // airborne: the pattern says nothing
  kUnknown,  // the pattern fits no face well enough
};

struct FaceDecision {
  FaceEvidence evidence = FaceEvidence::kNone;
  int face = kNoFace;
  constexpr bool operator==(const FaceDecision&) const = default;
};

constexpr int popcount12(unsigned w) {
  int n = 0;
  for (int b = 0; b < topo::kNodes; ++b) n += static_cast<int>((w >> b) & 1u);
  return n;
}

constexpr bool face_all_touching(int face, unsigned contacts) {
  const unsigned m = topo::face_node_mask(face);
  return (contacts & m) == m;
}
constexpr bool face_contains_all(int face, unsigned contacts) {
  return (contacts & ~topo::face_node_mask(face)) == 0;
}

// The candidate set of the rule above, as a 20-bit mask over faces.
constexpr std::uint32_t face_candidates(unsigned contacts) {
  std::uint32_t inside = 0;
  std::uint32_t covering = 0;
  for (int f = 0; f < topo::kFaces; ++f) {
    if (face_all_touching(f, contacts)) inside |= 1u << f;
    if (face_contains_all(f, contacts)) covering |= 1u << f;
  }
  return inside != 0 ? inside : covering;
}

constexpr FaceDecision decide_face(unsigned contacts, int last_face) {
  contacts &= (1u << topo::kNodes) - 1u;
  if (contacts == 0) return {FaceEvidence::kNone, last_face};
  const bool have_last = last_face >= 0 && last_face < topo::kFaces;
  const std::uint32_t candidates = face_candidates(contacts);
  if (have_last && ((candidates >> last_face) & 1u) != 0) return {FaceEvidence::kFace, last_face};
  int count = 0;
  int only = kNoFace;
  for (int f = 0; f < topo::kFaces; ++f) {
    if (((candidates >> f) & 1u) != 0) {
      ++count;
      only = f;
    }
  }
  if (count == 1) return {FaceEvidence::kFace, only};
  if (have_last && popcount12(contacts & topo::face_node_mask(last_face)) >= 2) {
    return {FaceEvidence::kFace, last_face};
  }
  return {FaceEvidence::kUnknown, kNoFace};
}

}  // namespace sb::fw
