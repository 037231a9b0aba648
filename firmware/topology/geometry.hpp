#pragma once
// Nominal geometry of the 6-strut icosahedron, in exact integer units of a quarter rod length.
//
// The three rod pairs lie along x, y and z; each pair is offset by ±L/4 across its axis. Working in
// quarter-lengths keeps every node coordinate an integer, so the whole topology below (cables,
// faces, symmetries) is derived by exact constexpr arithmetic instead of being typed in.
#include <array>
#include <cstddef>
#include <cstdint>

namespace sb::topo {

// Deliberately not constexpr: reaching it while evaluating a constexpr table turns a wrong
// derivation into a compile error that names the reason.
inline void derivation_failed(const char* /*reason*/) {}

inline constexpr int kRods = 6;
inline constexpr int kNodes = 12;
inline constexpr int kCables = 24;
inline constexpr int kNonCableEdges = 6;
inline constexpr int kFaces = 20;
// The unit of every coordinate below: 1/kUnitsPerRod of a rod length (a quarter).
inline constexpr int kUnitsPerRod = 4;

struct IVec3 {
  int x = 0;
  int y = 0;
  int z = 0;
  constexpr int operator[](int axis) const { return axis == 0 ? x : (axis == 1 ? y : z); }
  constexpr bool operator==(const IVec3&) const = default;
};

constexpr IVec3 operator+(IVec3 a, IVec3 b) {
  return {a.x + b.x, a.y + b.y, a.z + b.z};
}
constexpr IVec3 operator-(IVec3 a, IVec3 b) {
  return {a.x - b.x, a.y - b.y, a.z - b.z};
}
constexpr IVec3 operator*(int k, IVec3 a) {
  return {k * a.x, k * a.y, k * a.z};
}
constexpr int dot(IVec3 a, IVec3 b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}
constexpr IVec3 cross(IVec3 a, IVec3 b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
constexpr int norm2(IVec3 a) {
  return dot(a, a);
}

constexpr IVec3 with_axis(int axis, int value, IVec3 v) {
  if (axis == 0) v.x = value;
  if (axis == 1) v.y = value;
  if (axis == 2) v.z = value;
  return v;
}

// Rod r lies along axis r/2; its pair is offset along axis (r/2 + 2) % 3, by +L/4 for even r and
// -L/4 for odd r. Node 2r is the rod's negative end, node 2r+1 its positive end.
// Index of rod r's endcap `end` (0: node 2r, 1: node 2r+1) in arrays over the nodes.
constexpr std::size_t endcap_node(int rod, int end) {
  return 2 * static_cast<std::size_t>(rod) + static_cast<std::size_t>(end);
}
constexpr int rod_axis(int rod) {
  return rod / 2;
}
constexpr int rod_offset_axis(int rod) {
  return (rod / 2 + 2) % 3;
}
constexpr int rod_of_node(int node) {
  return node / 2;
}
constexpr int other_end(int node) {
  return node ^ 1;
}

// Node position in quarter rod lengths: the rod ends are at ±2 along the rod axis, the offset is
// ±1.
constexpr IVec3 node_position_q(int node) {
  const int rod = rod_of_node(node);
  IVec3 p{};
  p = with_axis(rod_axis(rod), (node % 2 == 1) ? 2 : -2, p);
  p = with_axis(rod_offset_axis(rod), (rod % 2 == 0) ? 1 : -1, p);
  return p;
}

constexpr std::array<IVec3, kNodes> make_node_positions() {
  std::array<IVec3, kNodes> out{};
  for (int n = 0; n < kNodes; ++n) out[n] = node_position_q(n);
  return out;
}
inline constexpr std::array<IVec3, kNodes> kNodePositionsQ = make_node_positions();

// Squared distances in quarter units: a cable is L*sqrt(3/8) long (6/16 L^2), the ends of two
// parallel rods are L/2 apart (4/16 L^2), a rod is L (16/16 L^2).
inline constexpr int kCableLength2Q = 6;
inline constexpr int kNonCableLength2Q = 4;
inline constexpr int kRodLength2Q = 16;
static_assert(kRodLength2Q == kUnitsPerRod * kUnitsPerRod);

constexpr int distance2_q(int a, int b) {
  return norm2(kNodePositionsQ[a] - kNodePositionsQ[b]);
}

constexpr int node_index_of(IVec3 p) {
  for (int n = 0; n < kNodes; ++n) {
    if (kNodePositionsQ[n] == p) return n;
  }
  return -1;
}

}  // namespace sb::topo
