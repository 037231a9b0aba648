#pragma once
// Geometry of the whole robot: the nominal node positions in metres, the rotation that puts a
// chosen face down, and the two ground-truth readings of a deformed robot (which face is down,
// how it is oriented).
#include <array>

#include "firmware/topology/geometry.hpp"
#include "sim_hal/vec3.hpp"

namespace sb::sim {

using NodePositions = std::array<Vec3, topo::kNodes>;

// firmware/topology's quarter-rod geometry scaled to metres, centred on the origin.
NodePositions nominal_nodes_m(double rod_length_m);

// Rotation that turns face `face`'s outward normal to point into the ground, i.e. along −up
// (a unit vector; (0, 0, 1) on flat ground), followed by a turn of yaw_rad about up.
Mat3 face_down_rotation(int face, double yaw_rad, Vec3 up = {0.0, 0.0, 1.0});

// The face whose outward normal (from the current, possibly deformed, node positions) points
// most nearly along `down`. Normals are those of the faces' own triangles, so it is defined for
// any shape and any orientation, and for a robot resting on a face it is that face.
int face_most_along(const NodePositions& nodes, Vec3 down);

// Best-fit rotation R (Kabsch, proper: det = +1) with nodes − centroid ≈ R · nominal.
Mat3 best_fit_rotation(const NodePositions& nodes, const NodePositions& nominal);

}  // namespace sb::sim
