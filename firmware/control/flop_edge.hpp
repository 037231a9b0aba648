#pragma once
// The flop edge: the edge of the base face whose outward direction (face centroid -> edge
// midpoint) is closest in angle to the goal direction projected onto the face plane. Open faces
// flop only over their two cable edges (slots 0 = DE and 1 = EF), never over DF.
#include <array>

#include "firmware/common/vec3.hpp"
#include "firmware/pooling/flop_states.hpp"

namespace sb::fw {

inline constexpr int kNoFlopState = -1;
inline constexpr int kNoEdgeSlot = -1;

// Scores (cosines) closer than this are a tie, won by the lower slot, so a goal exactly between
// two edges gives the same answer on every board despite rounding.
inline constexpr float kFlopEdgeTieCosine = 1e-5f;
// A goal within about 0.06 degrees of the face normal has no usable direction in the face plane.
inline constexpr float kMinInPlaneFraction = 1e-3f;

inline Vec3f to_vec3f(topo::IVec3 v) {
  return {static_cast<float>(v.x), static_cast<float>(v.y), static_cast<float>(v.z)};
}

// The flop edges of `face` ranked toward goal_body: slots[0] is the best (closest in angle), then
// the next best; ties go to the lower slot. count is the face's flop edge count, or 0 when the
// face is not a face or the goal has no direction in the face plane; best_cos is the cosine of
// the best edge's angle to the goal. Recoveries try the next edges when the best one stalls.
struct RankedSlots {
  std::array<int, topo::kMaxFlopEdges> slots{kNoEdgeSlot, kNoEdgeSlot, kNoEdgeSlot};
  int count = 0;
  float best_cos = -2.0f;
};

inline RankedSlots rank_flop_slots(int face, Vec3f goal_body) {
  RankedSlots r;
  if (face < 0 || face >= topo::kFaces || !is_finite(goal_body)) return r;
  const float goal_norm = norm(goal_body);
  if (!(goal_norm > 0.0f)) return r;
  const topo::Face& f = topo::kFaceList[face];
  const Vec3f n = to_vec3f(f.normal());
  const Vec3f unit_n = (1.0f / norm(n)) * n;
  const Vec3f in_plane = goal_body - dot(goal_body, unit_n) * unit_n;
  const float in_plane_norm = norm(in_plane);
  if (in_plane_norm < kMinInPlaneFraction * goal_norm) return r;

  std::array<float, 3> cos{};
  for (int slot = 0; slot < f.flop_edge_count(); ++slot) {
    const Vec3f out = to_vec3f(f.edge_outward_x6(slot));
    cos[slot] = dot(in_plane, out) / (in_plane_norm * norm(out));
  }
  // Each rank picks, among the slots not ranked yet in slot order, the one a later slot beats
  // only by more than the tie margin: rank 0 is exactly the single-best choice.
  std::array<bool, 3> taken{};
  for (; r.count < f.flop_edge_count(); ++r.count) {
    int best = kNoEdgeSlot;
    for (int slot = 0; slot < f.flop_edge_count(); ++slot) {
      if (taken[slot]) continue;
      if (best == kNoEdgeSlot || cos[slot] > cos[best] + kFlopEdgeTieCosine) best = slot;
    }
    taken[best] = true;
    r.slots[r.count] = best;
  }
  r.best_cos = cos[r.slots[0]];
  return r;
}

// Edge slot of `face` to flop over toward goal_body, or kNoEdgeSlot when the face is not a face
// or the goal has no direction in the face plane.
inline int choose_flop_slot(int face, Vec3f goal_body) {
  return rank_flop_slots(face, goal_body).slots[0];
}

// The flop state (pool::kFlopStateList index) for face and the rank-th best edge toward the goal
// (0: the best; a rank past the face's edges wraps round), or kNoFlopState.
inline int choose_flop_state(int face, Vec3f goal_body, int rank = 0) {
  const RankedSlots r = rank_flop_slots(face, goal_body);
  if (r.count == 0) return kNoFlopState;
  return pool::flop_state_index(face, r.slots[(rank < 0 ? 0 : rank) % r.count]);
}

// The rank (0 the best toward goal_body) whose edge of `face` choose_flop_state() turns into
// `state`, or -1 when no rank does (another face, or an edge that is no flop edge).
// With the face's edges ranked once (rank_flop_slots), for many states.
inline int flop_edge_rank(const RankedSlots& ranked, int face, int state) {
  for (int rank = 0; rank < ranked.count; ++rank) {
    if (pool::flop_state_index(face, ranked.slots[rank]) == state) return rank;
  }
  return -1;
}

inline int flop_edge_rank(int face, Vec3f goal_body, int state) {
  return flop_edge_rank(rank_flop_slots(face, goal_body), face, state);
}

}  // namespace sb::fw
