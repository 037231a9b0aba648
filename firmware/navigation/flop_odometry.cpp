#include "firmware/navigation/flop_odometry.hpp"

#include <cmath>

namespace sb::fw::nav {
namespace {

Vec3f to_vec3f(topo::IVec3 v) {
  return {static_cast<float>(v.x), static_cast<float>(v.y), static_cast<float>(v.z)};
}

Vec3f unit(Vec3f v) {
  return (1.0f / norm(v)) * v;
}

constexpr float kRodsPerUnit = 1.0f / static_cast<float>(topo::kUnitsPerRod);

FlopStep make_step(int face, int edge_slot) {
  FlopStep out;
  out.old_face = face;
  out.edge_slot = edge_slot;
  out.new_face = face_across(face, edge_slot);
  if (out.new_face < 0) return out;
  const topo::Edge e = topo::kFaceList[face].edge(edge_slot);
  const Mat3f ground = face_ground_frame(face);
  const Vec3f centroid = face_centroid_rods(face);
  const Vec3f a = ground * (node_position_rods(e.a) - centroid);
  const Vec3f b = ground * (node_position_rods(e.b) - centroid);
  const Vec3f axis = unit(b - a);
  // Both the new face's normal and "down" are perpendicular to the edge, so one turn about it
  // takes the one to the other; its sign is whichever way the new face lies.
  const Vec3f new_normal = ground * unit(to_vec3f(topo::kFaceList[out.new_face].normal()));
  const Vec3f down{0.0f, 0.0f, -1.0f};
  const float angle_rad = std::atan2(dot(axis, cross(new_normal, down)), dot(new_normal, down));
  out.rotation = rotation_about(axis, angle_rad);
  out.tilt_rad = std::fabs(angle_rad);
  const Vec3f new_centroid =
      out.rotation * (ground * (face_centroid_rods(out.new_face) - centroid) - a) + a;
  out.step_x_rods = new_centroid.x;
  out.step_y_rods = new_centroid.y;
  const Mat3f new_in_old = out.rotation * ground * transpose(face_ground_frame(out.new_face));
  out.yaw_rad = std::atan2(new_in_old.rows[1].x, new_in_old.rows[0].x);
  return out;
}

}  // namespace

Vec3f node_position_rods(int node) {
  return kRodsPerUnit * to_vec3f(topo::kNodePositionsQ[node]);
}

Vec3f face_centroid_rods(int face) {
  return (kRodsPerUnit / 3.0f) * to_vec3f(topo::kFaceList[face].centroid_x3());
}

Mat3f face_ground_frame(int face) {
  const topo::Face& f = topo::kFaceList[face];
  const Vec3f up = -1.0f * unit(to_vec3f(f.normal()));
  const Vec3f x = unit(to_vec3f(f.edge_outward_x6(0)));
  return Mat3f{{x, cross(up, x), up}};
}

int face_across(int face, int edge_slot) {
  const topo::Edge e = topo::kFaceList[face].edge(edge_slot);
  for (int g = 0; g < topo::kFaces; ++g) {
    if (g != face && topo::kFaceList[g].has(e.a) && topo::kFaceList[g].has(e.b)) return g;
  }
  return -1;
}

int shared_edge_slot(int face, int other) {
  for (int slot = 0; slot < 3; ++slot) {
    if (other != face && face_across(face, slot) == other) return slot;
  }
  return -1;
}

FlopOdometryTable::FlopOdometryTable() {
  for (int f = 0; f < topo::kFaces; ++f) {
    for (int slot = 0; slot < 3; ++slot) steps_[face_edge_index(f, slot)] = make_step(f, slot);
  }
}

}  // namespace sb::fw::nav
