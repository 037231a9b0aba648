#pragma once
// Flop odometry: what one flop does to the robot's pose, derived from the nominal geometry.
//
// Resting on a face, the attitude is fixed up to yaw: the face's outward normal points down. Each
// face gets a ground frame (origin at its centroid, z up, x towards the midpoint of its edge slot
// 0), so a flop is a rigid motion between two ground frames: the turn about the shared edge that
// brings the new face down, seen in the old frame as a yaw and a planar step of the contact
// triangle's centroid. Exact in rotation, nominal in position (the real robot deforms and slips).
#include <array>
#include <cstdint>

#include "firmware/common/mat3.hpp"
#include "firmware/pooling/flop_states.hpp"

namespace sb::fw::nav {

// Every (face, edge slot), the 48 flop states and the 12 non-cable sides: a tumble over a DF side
// is a motion of the robot too, even though no policy aims for it, and the odometer follows it.
inline constexpr int kFaceEdges = topo::kFaces * 3;

constexpr int face_edge_index(int face, int edge_slot) {
  return face * 3 + edge_slot;
}

struct FlopStep {
  int old_face = -1;
  int edge_slot = -1;
  int new_face = -1;
  // The turn about the edge (a line on the ground), in the old face's ground frame.
  Mat3f rotation{};
  float tilt_rad = 0.0f;  // angle turned: pi minus the dihedral angle at the edge
  // The new face's ground frame seen in the old one: its x axis at yaw_rad, its origin (the new
  // contact centroid) at step, in rod lengths so that one table serves every rod length.
  float yaw_rad = 0.0f;
  float step_x_rods = 0.0f;
  float step_y_rods = 0.0f;
};

// Rotation body -> ground frame of `face` (rows: the frame's x, y, z axes in body coordinates).
Mat3f face_ground_frame(int face);
// Face centroid in body coordinates, in rod lengths (the ground frame's origin).
Vec3f face_centroid_rods(int face);
// Node position in body coordinates, in rod lengths (topo's quarter units / 4).
Vec3f node_position_rods(int node);

// The other face that shares edge `edge_slot` of `face` (every surface edge has two faces).
int face_across(int face, int edge_slot);
// Edge slot of `face` shared with `other`, or -1 when they share no edge.
int shared_edge_slot(int face, int other);

// The steps of all 60 face edges, computed once from the topology (no trigonometry per flop).
class FlopOdometryTable {
 public:
  FlopOdometryTable();
  const FlopStep& step(int face, int edge_slot) const {
    return steps_[face_edge_index(face, edge_slot)];
  }
  const FlopStep& of_flop_state(int s) const {
    const pool::FlopState& fs = pool::kFlopStateList[s];
    return step(fs.face, fs.edge_slot);
  }

 private:
  std::array<FlopStep, kFaceEdges> steps_{};
};

}  // namespace sb::fw::nav
