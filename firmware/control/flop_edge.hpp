#pragma once
// The flop edge: the edge of the base face whose outward direction (face centroid -> edge
// midpoint) is closest in angle to the goal direction projected onto the face plane. Open faces
// flop only over their two cable edges (slots 0 = DE and 1 = EF), never over DF.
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

// Edge slot of `face` to flop over toward goal_body, or kNoEdgeSlot when the face is not a face
// or the goal has no direction in the face plane.
inline int choose_flop_slot(int face, Vec3f goal_body) {
  if (face < 0 || face >= topo::kFaces || !is_finite(goal_body)) return kNoEdgeSlot;
  const float goal_norm = norm(goal_body);
  if (!(goal_norm > 0.0f)) return kNoEdgeSlot;
  const topo::Face& f = topo::kFaceList[face];
  const Vec3f n = to_vec3f(f.normal());
  const Vec3f unit_n = (1.0f / norm(n)) * n;
  const Vec3f in_plane = goal_body - dot(goal_body, unit_n) * unit_n;
  const float in_plane_norm = norm(in_plane);
  if (in_plane_norm < kMinInPlaneFraction * goal_norm) return kNoEdgeSlot;

  int best_slot = kNoEdgeSlot;
  float best_cos = -2.0f;
  for (int slot = 0; slot < f.flop_edge_count(); ++slot) {
    const Vec3f out = to_vec3f(f.edge_outward_x6(slot));
    const float c = dot(in_plane, out) / (in_plane_norm * norm(out));
    if (c > best_cos + kFlopEdgeTieCosine) {
      best_cos = c;
      best_slot = slot;
    }
  }
  return best_slot;
}

// The flop state (pool::kFlopStateList index) for face and goal, or kNoFlopState.
inline int choose_flop_state(int face, Vec3f goal_body) {
  const int slot = choose_flop_slot(face, goal_body);
  return slot == kNoEdgeSlot ? kNoFlopState : pool::flop_state_index(face, slot);
}

}  // namespace sb::fw
