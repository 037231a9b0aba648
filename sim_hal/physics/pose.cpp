#include "sim_hal/physics/pose.hpp"

#include <Eigen/Dense>
#include <cmath>

#include "firmware/topology/faces.hpp"

namespace sb::sim {
namespace {

Eigen::Vector3d eig(Vec3 v) {
  return {v.x, v.y, v.z};
}

Mat3 to_mat3(const Eigen::Matrix3d& m) {
  Mat3 out{};
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) out[r][c] = m(r, c);
  }
  return out;
}

}  // namespace

NodePositions nominal_nodes_m(double rod_length_m) {
  NodePositions out{};
  const double quarter_m = rod_length_m / 4.0;
  for (int n = 0; n < topo::kNodes; ++n) {
    const topo::IVec3 q = topo::kNodePositionsQ[n];
    out[n] = {quarter_m * q.x, quarter_m * q.y, quarter_m * q.z};
  }
  return out;
}

Mat3 face_down_rotation(int face, double yaw_rad, Vec3 up) {
  const topo::IVec3 n = topo::kFaceList[face].normal();
  const Eigen::Vector3d outward = Eigen::Vector3d(n.x, n.y, n.z).normalized();
  const Eigen::Vector3d world_up = eig(up).normalized();
  // No face normal of the icosahedron is along an axis, so on flat ground the shortest turn is
  // well defined; FromTwoVectors copes with the antiparallel case anyway.
  const Eigen::Matrix3d down =
      Eigen::Quaterniond::FromTwoVectors(outward, -world_up).toRotationMatrix();
  const Eigen::Matrix3d yaw = Eigen::AngleAxisd(yaw_rad, world_up).toRotationMatrix();
  return to_mat3(yaw * down);
}

int face_most_along(const NodePositions& nodes, Vec3 down) {
  int best = 0;
  double best_cos = -2.0;
  for (int f = 0; f < topo::kFaces; ++f) {
    const auto& k = topo::kFaceList[f].nodes;
    const Vec3 normal = cross(nodes[k[1]] - nodes[k[0]], nodes[k[2]] - nodes[k[0]]);
    const double c = dot(normal, down) / norm(normal);
    if (c > best_cos) {
      best_cos = c;
      best = f;
    }
  }
  return best;
}

Mat3 best_fit_rotation(const NodePositions& nodes, const NodePositions& nominal) {
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  Eigen::Vector3d nominal_centroid = Eigen::Vector3d::Zero();
  for (int n = 0; n < topo::kNodes; ++n) {
    centroid += eig(nodes[n]);
    nominal_centroid += eig(nominal[n]);
  }
  centroid /= topo::kNodes;
  nominal_centroid /= topo::kNodes;
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  for (int n = 0; n < topo::kNodes; ++n) {
    covariance += (eig(nodes[n]) - centroid) * (eig(nominal[n]) - nominal_centroid).transpose();
  }
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(covariance,
                                              Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  // A reflection fits a mirrored shape; the robot's pose is a rotation.
  d(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0.0 ? -1.0 : 1.0;
  return to_mat3(svd.matrixU() * d * svd.matrixV().transpose());
}

}  // namespace sb::sim
