#pragma once
// A small float 3x3 matrix for rotations between the body frame and a ground frame (flop
// odometry, attitude). Row-major: v_out = m * v_in.
#include <array>
#include <cmath>

#include "firmware/common/vec3.hpp"

namespace sb::fw {

struct Mat3f {
  std::array<Vec3f, 3> rows{Vec3f{1.0f, 0.0f, 0.0f}, Vec3f{0.0f, 1.0f, 0.0f},
                            Vec3f{0.0f, 0.0f, 1.0f}};
};

constexpr Vec3f operator*(const Mat3f& m, Vec3f v) {
  return {dot(m.rows[0], v), dot(m.rows[1], v), dot(m.rows[2], v)};
}

constexpr Mat3f transpose(const Mat3f& m) {
  const auto& r = m.rows;
  return Mat3f{{Vec3f{r[0].x, r[1].x, r[2].x}, Vec3f{r[0].y, r[1].y, r[2].y},
                Vec3f{r[0].z, r[1].z, r[2].z}}};
}

constexpr Mat3f operator*(const Mat3f& a, const Mat3f& b) {
  const Mat3f bt = transpose(b);
  Mat3f out{};
  for (int r = 0; r < 3; ++r) {
    out.rows[r] = {dot(a.rows[r], bt.rows[0]), dot(a.rows[r], bt.rows[1]),
                   dot(a.rows[r], bt.rows[2])};
  }
  return out;
}

// Rotation by angle_rad about the unit vector axis (right hand), Rodrigues' formula.
inline Mat3f rotation_about(Vec3f axis, float angle_rad) {
  const float c = std::cos(angle_rad);
  const float s = std::sin(angle_rad);
  const float t = 1.0f - c;
  const float x = axis.x;
  const float y = axis.y;
  const float z = axis.z;
  return Mat3f{{Vec3f{t * x * x + c, t * x * y - s * z, t * x * z + s * y},
                Vec3f{t * x * y + s * z, t * y * y + c, t * y * z - s * x},
                Vec3f{t * x * z - s * y, t * y * z + s * x, t * z * z + c}}};
}

inline Mat3f yaw_rotation(float yaw_rad) {
  return rotation_about(Vec3f{0.0f, 0.0f, 1.0f}, yaw_rad);
}

}  // namespace sb::fw
