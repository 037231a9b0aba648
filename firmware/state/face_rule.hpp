#pragma once
// Which face the robot stands on, given one debounced 12-bit contact pattern, the mask of the bits
// that are known (a strut whose status is stale contributes none), and the face it stood on before.
//
// Complete data (every bit known), defined for all 4096 patterns:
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
//
// Partial data (some struts unknown). A face is consistent with the known bits when every known
// node of it touches and every known contact lies in it; its support is its known contacts.
//
//   P1. no known contact                                        -> no evidence (hold)
//   P2. no face contains every known contact (extra contacts)   -> the complete rule's, with
//       "fully in contact" read as "every known node touches, >= 2 do"; failing that, the
//       complete rule with the unknown bits as 0
//   P3. the last face is consistent with support >= 2           -> keep it
//   P4. exactly one consistent face has support >= 2            -> that face
//   P5. several do, and exactly one of them shares an edge
//       with the last face (a flop crosses one edge)            -> that face
//   P6. otherwise                                               -> no evidence (hold)
//
// Every face answered is the complete rule's answer for some value of the unknown bits (P3-P5:
// its own unknown node touching, the others not), so it is never contradicted by a known bit. No
// face has both ends of a rod, so with one strut unknown every face keeps >= 2 known nodes; the 20
// faces then leave 19 different known patterns: the two faces across the non-cable side whose
// apexes are that strut's two ends look the same. Resting on any other face names it; on one of
// those two, P3/P5 name it when the robot flopped onto it (it shares a cable edge with the face
// before, its twin does not). With two struts unknown, faces across a cable edge -- a real flop --
// can look the same, which is why the board claims no state then (strut_node.cpp).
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

// The one face all of whose nodes touch, or kNoFace when none or several do.
constexpr int only_face_in_contact(unsigned contacts) {
  int only = kNoFace;
  for (int f = 0; f < topo::kFaces; ++f) {
    if (!face_all_touching(f, contacts)) continue;
    if (only != kNoFace) return kNoFace;
    only = f;
  }
  return only;
}

// Every known node of the face touches, and every known contact lies in it. `contacts` must
// already be masked with `known`.
constexpr bool face_consistent(int face, unsigned contacts, unsigned known) {
  const unsigned m = topo::face_node_mask(face);
  return (contacts & ~m) == 0 && (contacts & m) == (known & m);
}

// P2: no face contains every known contact. The complete rule's "faces fully in contact" on the
// known bits: faces whose known nodes all touch, >= 2 of them. The last one if it is one, else the
// only one, else the complete rule with the unknown bits as 0.
constexpr FaceDecision decide_face_extra_contacts(unsigned contacts, unsigned known,
                                                  int last_face) {
  const bool have_last = last_face >= 0 && last_face < topo::kFaces;
  int count = 0;
  int only = kNoFace;
  for (int f = 0; f < topo::kFaces; ++f) {
    const unsigned m = topo::face_node_mask(f);
    if ((contacts & m) != (known & m) || popcount12(contacts & m) < 2) continue;
    if (have_last && f == last_face) return {FaceEvidence::kFace, last_face};
    ++count;
    only = f;
  }
  if (count == 1) return {FaceEvidence::kFace, only};
  return decide_face(contacts, last_face);
}

// The rule above for partial data; bits of `contacts` outside `known` are ignored. With every bit
// known it is decide_face(contacts, last_face).
constexpr FaceDecision decide_face(unsigned contacts, unsigned known, int last_face) {
  constexpr unsigned kAll = (1u << topo::kNodes) - 1u;
  known &= kAll;
  contacts &= known;
  if (known == kAll) return decide_face(contacts, last_face);
  if (contacts == 0) return {FaceEvidence::kNone, last_face};
  const bool have_last = last_face >= 0 && last_face < topo::kFaces;
  bool covered = false;  // some face contains every known contact
  const unsigned last_mask = have_last ? topo::face_node_mask(last_face) : 0u;
  bool keep_last = false;
  int count = 0;
  int only = kNoFace;
  int neighbours = 0;  // fitting faces that share an edge with the last face
  int neighbour = kNoFace;
  for (int f = 0; f < topo::kFaces; ++f) {
    const unsigned m = topo::face_node_mask(f);
    if ((contacts & ~m) != 0) continue;
    covered = true;
    if (!face_consistent(f, contacts, known) || popcount12(contacts & m) < 2) continue;
    if (have_last && f == last_face) keep_last = true;
    ++count;
    only = f;
    if (f != last_face && popcount12(m & last_mask) == 2) {
      ++neighbours;
      neighbour = f;
    }
  }
  if (!covered) return decide_face_extra_contacts(contacts, known, last_face);
  if (keep_last) return {FaceEvidence::kFace, last_face};
  if (count == 1) return {FaceEvidence::kFace, only};
  if (count > 1 && neighbours == 1) return {FaceEvidence::kFace, neighbour};
  return {FaceEvidence::kNone, last_face};
}

// The faces the contacts leave possible, as a 20-bit mask: with every bit known, the faces fully in
// contact; with some unknown, the faces consistent with the known bits that have >= 2 known
// contacts. Where the rules above name no face, a recovery chooses among these (none: the contacts
// fit no face at all; several: a rest on two faces, or mirror faces a silent strut hides).
constexpr std::uint32_t faces_fitting(unsigned contacts, unsigned known) {
  constexpr unsigned kAll = (1u << topo::kNodes) - 1u;
  known &= kAll;
  contacts &= known;
  std::uint32_t mask = 0;
  for (int f = 0; f < topo::kFaces; ++f) {
    const bool fits = known == kAll ? face_all_touching(f, contacts)
                                    : face_consistent(f, contacts, known) &&
                                          popcount12(contacts & topo::face_node_mask(f)) >= 2;
    if (fits) mask |= 1u << f;
  }
  return mask;
}

}  // namespace sb::fw
