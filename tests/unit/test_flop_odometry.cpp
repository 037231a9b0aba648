// Flop odometry against the topology: all 48 flop states, loops of flops, and an independent
// roller that turns the 12 nodes about each edge in 3D (double precision, no table).
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <numbers>
#include <random>
#include <set>
#include <vector>

#include "firmware/navigation/odometry_estimate.hpp"
#include "tests/unit/counting_allocator.hpp"

namespace sb::fw::nav {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr float kTol = 2e-5f;

float length(Vec3f v) {
  return norm(v);
}

void expect_near(Vec3f a, Vec3f b, float tol, const std::string& what) {
  EXPECT_LT(length(a - b), tol) << what << ": (" << a.x << ", " << a.y << ", " << a.z << ") vs ("
                                << b.x << ", " << b.y << ", " << b.z << ")";
}

Vec3f unit_normal(int face) {
  const topo::IVec3 n = topo::kFaceList[face].normal();
  const Vec3f v{static_cast<float>(n.x), static_cast<float>(n.y), static_cast<float>(n.z)};
  return (1.0f / norm(v)) * v;
}

const FlopOdometryTable& table() {
  static const FlopOdometryTable t;
  return t;
}

// ---- an independent roller: the rigid body's 12 nodes in the world, turned about each edge ----
struct D3 {
  double x = 0, y = 0, z = 0;
};
D3 operator-(D3 a, D3 b) {
  return {a.x - b.x, a.y - b.y, a.z - b.z};
}
D3 operator+(D3 a, D3 b) {
  return {a.x + b.x, a.y + b.y, a.z + b.z};
}
D3 operator*(double k, D3 a) {
  return {k * a.x, k * a.y, k * a.z};
}
double ddot(D3 a, D3 b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}
D3 dcross(D3 a, D3 b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
D3 dunit(D3 a) {
  return (1.0 / std::sqrt(ddot(a, a))) * a;
}
// Rodrigues on a vector.
D3 turn(D3 v, D3 axis, double angle) {
  return std::cos(angle) * v + std::sin(angle) * dcross(axis, v) +
         (ddot(axis, v) * (1.0 - std::cos(angle))) * axis;
}

struct Roller {
  std::array<D3, topo::kNodes> world{};  // rod lengths
  int face = -1;

  D3 face_normal_world(int f) const {
    const auto& k = topo::kFaceList[f].nodes;
    return dunit(dcross(world[k[1]] - world[k[0]], world[k[2]] - world[k[0]]));
  }
  // Start resting on `f`, in f's ground frame as the table defines it (origin at the centroid,
  // z = minus the outward normal, x towards edge slot 0's midpoint), worked out here in double.
  void start(int f) {
    face = f;
    const topo::Face& face_f = topo::kFaceList[f];
    const D3 up = -1.0 * dunit(from_q(face_f.normal()));
    const D3 x = dunit(from_q(face_f.edge_outward_x6(0)));
    const D3 y = dcross(up, x);
    const double rods_per_unit = 1.0 / topo::kUnitsPerRod;
    const D3 c = (rods_per_unit / 3.0) * from_q(face_f.centroid_x3());
    for (int n = 0; n < topo::kNodes; ++n) {
      const D3 p = rods_per_unit * from_q(topo::kNodePositionsQ[n]) - c;
      world[n] = {ddot(x, p), ddot(y, p), ddot(up, p)};
    }
  }
  static D3 from_q(topo::IVec3 v) { return {double(v.x), double(v.y), double(v.z)}; }
  // Tip over the edge shared with `next`, about the ground line through its two nodes.
  void flop_to(int next) {
    const int slot = shared_edge_slot(face, next);
    ASSERT_GE(slot, 0);
    const topo::Edge e = topo::kFaceList[face].edge(slot);
    const D3 a = world[e.a];
    const D3 axis = dunit(world[e.b] - a);
    const D3 n = face_normal_world(next);
    const D3 down{0, 0, -1};
    const double angle = std::atan2(ddot(axis, dcross(n, down)), ddot(n, down));
    for (D3& p : world) p = a + turn(p - a, axis, angle);
    face = next;
  }
  D3 centroid() const {
    const auto& k = topo::kFaceList[face].nodes;
    return (1.0 / 3.0) * (world[k[0]] + world[k[1]] + world[k[2]]);
  }
};

// The body rotation that takes the start world positions to the current ones (node differences
// span 3D, so three independent ones fix it).
struct Motion {
  bool rigid_yaw = false;
  double yaw_rad = 0;
};
Motion motion_since(const Roller& start, const Roller& now) {
  // Rotation about the vertical + translation: compare the node-to-node vectors.
  const D3 u0 = start.world[1] - start.world[0];
  const D3 u1 = now.world[1] - now.world[0];
  const double yaw = std::atan2(u1.y, u1.x) - std::atan2(u0.y, u0.x);
  Motion m;
  m.yaw_rad = std::remainder(yaw, 2 * kPi);
  m.rigid_yaw = true;
  for (int n = 1; n < topo::kNodes; ++n) {
    const D3 v0 = start.world[n] - start.world[0];
    const D3 v1 = now.world[n] - now.world[0];
    const D3 r{std::cos(m.yaw_rad) * v0.x - std::sin(m.yaw_rad) * v0.y,
               std::sin(m.yaw_rad) * v0.x + std::cos(m.yaw_rad) * v0.y, v0.z};
    const D3 d = r - v1;
    if (std::sqrt(ddot(d, d)) > 1e-9) m.rigid_yaw = false;
  }
  return m;
}

// ---- the 48 flop states ---------------------------------------------------------------------

TEST(FlopOdometry, EveryFlopStateTurnsAboutItsEdgeOntoTheFaceAcrossIt) {
  for (int s = 0; s < pool::kFlopStates; ++s) {
    const FlopStep& st = table().of_flop_state(s);
    const pool::FlopState fs = pool::kFlopStateList[s];
    SCOPED_TRACE("flop state " + std::to_string(s));
    ASSERT_EQ(st.old_face, fs.face);
    ASSERT_EQ(st.edge_slot, fs.edge_slot);
    ASSERT_GE(st.new_face, 0);
    ASSERT_NE(st.new_face, st.old_face);
    const topo::Edge e = topo::kFaceList[fs.face].edge(fs.edge_slot);
    EXPECT_TRUE(topo::kFaceList[st.new_face].has(e.a) && topo::kFaceList[st.new_face].has(e.b));
    EXPECT_TRUE(topo::is_cable(e.a, e.b)) << "a flop edge is a cable";

    const Mat3f g = face_ground_frame(st.old_face);
    const Vec3f down{0, 0, -1};
    // Before: the old face's normal points down. After: the new face's does.
    expect_near(g * unit_normal(st.old_face), down, kTol, "old normal before");
    expect_near(st.rotation * (g * unit_normal(st.new_face)), down, kTol, "new normal after");
    // A rotation: orthonormal rows, right-handed.
    const Mat3f& q = st.rotation;
    for (int r = 0; r < 3; ++r) EXPECT_NEAR(length(q.rows[r]), 1.0f, kTol);
    EXPECT_NEAR(dot(cross(q.rows[0], q.rows[1]), q.rows[2]), 1.0f, kTol);
    // The edge's nodes stay where they are (it turns about the edge), and the whole body stays
    // above the ground with the new face's three nodes on it: the turn goes the right way.
    const Vec3f c = face_centroid_rods(st.old_face);
    const Vec3f a = g * (node_position_rods(e.a) - c);
    for (int n = 0; n < topo::kNodes; ++n) {
      const Vec3f p = g * (node_position_rods(n) - c);
      const Vec3f after = st.rotation * (p - a) + a;
      if (n == e.a || n == e.b) expect_near(after, p, kTol, "edge node " + std::to_string(n));
      EXPECT_GT(after.z, -kTol) << "node " << n << " below ground";
      if (topo::kFaceList[st.new_face].has(n)) {
        EXPECT_NEAR(after.z, 0.0f, kTol);
      }
    }
    // The turn is the supplement of the dihedral angle, between 0 and 90 degrees for this
    // nearly round body.
    EXPECT_GT(st.tilt_rad, 0.1f);
    EXPECT_LT(st.tilt_rad, static_cast<float>(kPi / 2));
    // The new ground frame in the old one is a pure yaw about the vertical.
    const Mat3f new_in_old = q * g * transpose(face_ground_frame(st.new_face));
    expect_near(new_in_old.rows[2], Vec3f{0, 0, 1}, kTol, "new frame's z");
    EXPECT_NEAR(new_in_old.rows[0].x, std::cos(st.yaw_rad), kTol);
    EXPECT_NEAR(new_in_old.rows[1].x, std::sin(st.yaw_rad), kTol);
    // The contact centroid steps across the edge, towards the edge's outward direction.
    const topo::IVec3 out6 = topo::kFaceList[fs.face].edge_outward_x6(fs.edge_slot);
    const Vec3f outward = g * Vec3f{static_cast<float>(out6.x), static_cast<float>(out6.y),
                                    static_cast<float>(out6.z)};
    EXPECT_GT(dot(outward, Vec3f{st.step_x_rods, st.step_y_rods, 0.0f}), 0.0f);
  }
}

TEST(FlopOdometry, StepsFallIntoTheOrbitsOfTheSymmetryGroup) {
  // The 24 symmetries act transitively on each kind's 24 flop states, so within a kind every
  // tilt and step length is the same; a derivation mixing up frames would scatter them.
  for (int s = 0; s < pool::kFlopStates; ++s) {
    const int c = pool::canonical_state(pool::kind_of_state(s));
    const FlopStep& a = table().of_flop_state(s);
    const FlopStep& b = table().of_flop_state(c);
    EXPECT_NEAR(a.tilt_rad, b.tilt_rad, kTol) << s;
    EXPECT_NEAR(std::hypot(a.step_x_rods, a.step_y_rods), std::hypot(b.step_x_rods, b.step_y_rods),
                kTol)
        << s;
  }
}

TEST(FlopOdometry, AFlopThenItsReverseIsTheIdentity) {
  for (int f = 0; f < topo::kFaces; ++f) {
    for (int slot = 0; slot < 3; ++slot) {
      const FlopStep& go = table().step(f, slot);
      const int back_slot = shared_edge_slot(go.new_face, f);
      ASSERT_GE(back_slot, 0);
      const FlopStep& back = table().step(go.new_face, back_slot);
      EXPECT_EQ(back.new_face, f);
      // The same turn undone: the rotations, seen in one frame, are each other's inverse.
      OdometryEstimate est(table(), 1.0f);
      est.reset(f);
      ASSERT_EQ(est.on_landing(f, slot, go.new_face), LandingResult::kApplied);
      ASSERT_EQ(est.on_landing(go.new_face, back_slot, f), LandingResult::kApplied);
      EXPECT_NEAR(est.yaw_rad(), 0.0f, kTol) << f << "/" << slot;
      EXPECT_NEAR(est.x_m(), 0.0f, kTol);
      EXPECT_NEAR(est.y_m(), 0.0f, kTol);
      EXPECT_NEAR(back.tilt_rad, go.tilt_rad, kTol);
    }
  }
}

// ---- loops of flops -----------------------------------------------------------------------

// The flop graph: faces joined across cable edges (the 48 flop states, 24 undirected).
std::vector<std::vector<int>> flop_neighbours() {
  std::vector<std::vector<int>> out(topo::kFaces);
  for (int s = 0; s < pool::kFlopStates; ++s) {
    out[pool::kFlopStateList[s].face].push_back(table().of_flop_state(s).new_face);
  }
  return out;
}

// Every simple cycle of the flop graph up to max_len faces, each once (from its lowest face, in
// both directions, since the direction decides the sign of the yaw).
std::vector<std::vector<int>> flop_loops(std::size_t max_len) {
  const auto nb = flop_neighbours();
  std::vector<std::vector<int>> loops;
  std::vector<int> path;
  std::vector<bool> on(topo::kFaces, false);
  auto dfs = [&](auto& self, int start, int at) -> void {
    for (int next : nb[at]) {
      if (next == start && path.size() >= 3) loops.push_back(path);
      if (next <= start || on[next] || path.size() >= max_len) continue;
      on[next] = true;
      path.push_back(next);
      self(self, start, next);
      path.pop_back();
      on[next] = false;
    }
  };
  for (int start = 0; start < topo::kFaces; ++start) {
    path = {start};
    on[start] = true;
    dfs(dfs, start, start);
    on[start] = false;
  }
  return loops;
}

// The face angles at a vertex sum to less than 2 pi; the rest is the vertex's angle deficit
// (discrete Gaussian curvature). Derived here from the geometry, not assumed.
double angle_deficit(int node) {
  double sum = 0;
  for (const topo::Face& f : topo::kFaceList) {
    for (int k = 0; k < 3; ++k) {
      if (f.nodes[k] != node) continue;
      const topo::IVec3 p = topo::kNodePositionsQ[node];
      const topo::IVec3 a = topo::kNodePositionsQ[f.nodes[(k + 1) % 3]] - p;
      const topo::IVec3 b = topo::kNodePositionsQ[f.nodes[(k + 2) % 3]] - p;
      sum += std::acos(topo::dot(a, b) / std::sqrt(double(topo::norm2(a)) * topo::norm2(b)));
    }
  }
  return 2 * kPi - sum;
}

// The vertices on the left of a loop (seen from outside, in the direction of travel): the path
// from centroid to centroid crosses only the loop's edges, so cutting those edges out of the
// surface graph leaves two sides; the left one holds the far node of the first crossed edge in
// the old face's counter-clockwise order.
std::set<int> left_side(const std::vector<int>& loop) {
  std::set<std::pair<int, int>> crossed;
  for (std::size_t i = 0; i < loop.size(); ++i) {
    const int f = loop[i];
    const int slot = shared_edge_slot(f, loop[(i + 1) % loop.size()]);
    const topo::Edge e = topo::kFaceList[f].edge(slot);
    crossed.insert({e.a, e.b});
  }
  const int slot0 = shared_edge_slot(loop[0], loop[1]);
  const int seed = topo::kFaceList[loop[0]].nodes[(slot0 + 1) % 3];
  std::set<int> side{seed};
  std::vector<int> todo{seed};
  while (!todo.empty()) {
    const int n = todo.back();
    todo.pop_back();
    for (int m = 0; m < topo::kNodes; ++m) {
      if (!topo::is_surface_edge(n, m) || crossed.count({std::min(n, m), std::max(n, m)})) continue;
      if (side.insert(m).second) todo.push_back(m);
    }
  }
  return side;
}

TEST(FlopOdometry, EveryVertexHasTheSameAngleDeficitOfAThirdOfPi) {
  // All 12 vertices are alike under the symmetries, and the deficits of a closed surface sum to
  // 4 pi (Gauss-Bonnet), so each is pi/3: checked from the face angles.
  double total = 0;
  for (int n = 0; n < topo::kNodes; ++n) {
    EXPECT_NEAR(angle_deficit(n), kPi / 3, 1e-12) << n;
    total += angle_deficit(n);
  }
  EXPECT_NEAR(total, 4 * kPi, 1e-12);
}

TEST(FlopOdometry, ALoopBackToTheStartFaceIsAPureYawByTheCurvatureItEncloses) {
  // Rolling a polyhedron around a loop and back onto the start face turns it about the vertical
  // by the angle deficit it rolled around (the holonomy of the surface): pi/3 per vertex on the
  // loop's left, counter-clockwise seen from above. Loops with 6 vertices on each side give the
  // identity, the 8 faces around a non-cable side (its 2 vertices) give 2 pi/3.
  const auto loops = flop_loops(topo::kFaces);
  ASSERT_GT(loops.size(), 12u);
  std::map<std::size_t, int> by_left_count;
  int identities = 0;
  for (const auto& loop : loops) {
    std::string name;
    for (int f : loop) name += std::to_string(f) + " ";
    SCOPED_TRACE("loop " + name);
    Roller roller;
    roller.start(loop[0]);
    const Roller start = roller;
    OdometryEstimate est(table(), 1.0f);
    est.reset(loop[0]);
    for (std::size_t i = 1; i <= loop.size(); ++i) {
      const int from = loop[i - 1];
      const int to = loop[i % loop.size()];
      roller.flop_to(to);
      ASSERT_EQ(est.on_landing(from, shared_edge_slot(from, to), to), LandingResult::kApplied);
    }
    const Motion m = motion_since(start, roller);
    ASSERT_TRUE(m.rigid_yaw) << "a loop back to the start face is a pure yaw";
    const std::size_t left = left_side(loop).size();
    ++by_left_count[left];
    const double expected = std::remainder(double(left) * kPi / 3, 2 * kPi);
    EXPECT_NEAR(std::remainder(m.yaw_rad - expected, 2 * kPi), 0.0, 1e-9) << left << " left";
    // The odometry's frame composition says the same (float, a few flops).
    EXPECT_NEAR(wrap_angle_rad(est.yaw_rad() - static_cast<float>(m.yaw_rad)), 0.0f, 1e-4f);
    // The start face's centroid: where the odometry says, the roller agrees.
    const D3 c = roller.centroid();
    EXPECT_NEAR(est.x_m(), c.x, 1e-4);
    EXPECT_NEAR(est.y_m(), c.y, 1e-4);
    if (left % 6 == 0) {
      ++identities;
      EXPECT_NEAR(m.yaw_rad, 0.0, 1e-9);
    }
  }
  // The flop graph has 24 edges on 20 faces: 28 simple loops, each walked both ways, of 8 faces
  // (around each of the 6 non-cable sides), 12 or 16. Those with 6 vertices on either side come
  // back unturned.
  std::map<std::size_t, int> by_length;
  for (const auto& loop : loops) ++by_length[loop.size()];
  EXPECT_EQ(loops.size(), 56u);
  EXPECT_EQ(by_length, (std::map<std::size_t, int>{{8, 12}, {12, 32}, {16, 12}}));
  EXPECT_EQ(identities, 20);
  EXPECT_EQ(by_left_count,
            (std::map<std::size_t, int>{{2, 6}, {4, 12}, {6, 20}, {8, 12}, {10, 6}}));
}

TEST(FlopOdometry, TheEightFacesAroundEachNonCableSideTurnTheRobotByTwoThirdsOfPi) {
  for (const topo::Edge gap : topo::kNonCableEdgeList) {
    // The faces holding either end, ordered into a ring by the flop graph.
    std::vector<int> ring_faces;
    for (int f = 0; f < topo::kFaces; ++f) {
      if (topo::kFaceList[f].has(gap.a) || topo::kFaceList[f].has(gap.b)) ring_faces.push_back(f);
    }
    ASSERT_EQ(ring_faces.size(), 8u);
    const auto nb = flop_neighbours();
    std::vector<int> loop{ring_faces[0]};
    while (loop.size() < ring_faces.size()) {
      bool extended = false;
      for (int next : nb[loop.back()]) {
        const bool in_ring =
            std::find(ring_faces.begin(), ring_faces.end(), next) != ring_faces.end();
        if (in_ring && std::find(loop.begin(), loop.end(), next) == loop.end()) {
          loop.push_back(next);
          extended = true;
          break;
        }
      }
      ASSERT_TRUE(extended) << "the ring around a non-cable side is a loop of flops";
    }
    ASSERT_GE(shared_edge_slot(loop.back(), loop.front()), 0);
    OdometryEstimate est(table(), 1.5f);
    est.reset(loop[0]);
    for (std::size_t i = 1; i <= loop.size(); ++i) {
      const int from = loop[i - 1];
      const int to = loop[i % loop.size()];
      ASSERT_EQ(est.on_landing(from, shared_edge_slot(from, to), to), LandingResult::kApplied);
    }
    EXPECT_NEAR(std::fabs(est.yaw_rad()), 2 * kPi / 3, 1e-4) << gap.a << "-" << gap.b;
  }
}

// ---- the estimate --------------------------------------------------------------------------

TEST(OdometryEstimate, ARandomWalkOfFlopsMatchesTheRollerInMetres) {
  std::mt19937 rng(24);
  constexpr float kRodM = 1.5f;
  Roller roller;
  roller.start(0);
  OdometryEstimate est(table(), kRodM);
  est.reset(0);
  for (int i = 0; i < 500; ++i) {
    const auto& fs = topo::kFaceList[est.face()];
    const int slot = static_cast<int>(rng() % static_cast<unsigned>(fs.flop_edge_count()));
    const int next = table().step(est.face(), slot).new_face;
    ASSERT_EQ(est.on_landing(est.face(), slot, next), LandingResult::kApplied);
    roller.flop_to(next);
  }
  EXPECT_EQ(est.flops(), 500u);
  const D3 c = roller.centroid();
  // Float accumulation over 500 flops: well under a millimetre.
  EXPECT_NEAR(est.x_m(), kRodM * c.x, 1e-3);
  EXPECT_NEAR(est.y_m(), kRodM * c.y, 1e-3);
  // Attitude: the estimate's body -> start rotation puts each node where the roller has it.
  const Mat3f r = est.start_from_body();
  const Vec3f c0 = r * face_centroid_rods(est.face());
  for (int n = 0; n < topo::kNodes; ++n) {
    const Vec3f p = r * node_position_rods(n) - c0;
    const D3 w = roller.world[n] - c;
    EXPECT_NEAR(p.x, w.x, 1e-4);
    EXPECT_NEAR(p.y, w.y, 1e-4);
    EXPECT_NEAR(p.z, w.z, 1e-4);
  }
}

TEST(OdometryEstimate, ALandingOverAnotherEdgeThanAimedForIsThatEdgesStep) {
  // The board aimed over edge 0 but the robot went over edge 1 (a stalled flop falling the
  // other way): the faces say which motion it was.
  OdometryEstimate aimed(table(), 1.5f);
  OdometryEstimate went(table(), 1.5f);
  aimed.reset(0);
  went.reset(0);
  const int over_1 = table().step(0, 1).new_face;
  EXPECT_EQ(aimed.on_landing(0, 0, over_1), LandingResult::kAppliedOtherEdge);
  EXPECT_EQ(went.on_landing(0, 1, over_1), LandingResult::kApplied);
  EXPECT_EQ(aimed.yaw_rad(), went.yaw_rad());
  EXPECT_EQ(aimed.x_m(), went.x_m());
  EXPECT_EQ(aimed.y_m(), went.y_m());
  EXPECT_EQ(aimed.unexplained_landings(), 0u);
}

// Faces around node v, by breadth-first search over shared edges through v (any edge: a tumble
// over a non-cable side is a motion too): the shortest chain from `from` to `to`.
std::vector<int> ring_path(int from, int to, int v) {
  std::vector<int> previous(topo::kFaces, -1);
  std::vector<int> todo{from};
  previous[from] = from;
  for (std::size_t i = 0; i < todo.size(); ++i) {
    for (int slot = 0; slot < 3; ++slot) {
      if (!topo::kFaceList[todo[i]].edge(slot).has(v)) continue;
      const int next = face_across(todo[i], slot);
      if (previous[next] >= 0) continue;
      previous[next] = todo[i];
      todo.push_back(next);
    }
  }
  std::vector<int> path{to};
  while (path.back() != from) path.push_back(previous[path.back()]);
  return {path.rbegin(), path.rend()};
}

TEST(OdometryEstimate, ALandingOnAFaceSharingOneVertexRollsTheShorterWayAroundIt) {
  // A pivot on one endcap can pass the face between too briefly for a board to name it; the
  // robot went the short way round (2 flops, not 3), and the roller rolling that way agrees.
  int pairs = 0;
  for (int a = 0; a < topo::kFaces; ++a) {
    for (int b = 0; b < topo::kFaces; ++b) {
      int shared = 0;
      int v = -1;
      for (const int n : topo::kFaceList[a].nodes) {
        if (topo::kFaceList[b].has(n)) {
          ++shared;
          v = n;
        }
      }
      if (a == b || shared != 1) continue;
      ++pairs;
      const std::vector<int> path = ring_path(a, b, v);
      ASSERT_EQ(path.size(), 3u) << "two flops the short way round a ring of five";
      OdometryEstimate est(table(), 1.0f);
      est.reset(a);
      Roller roller;
      roller.start(a);
      for (std::size_t k = 1; k < path.size(); ++k) roller.flop_to(path[k]);
      ASSERT_EQ(est.on_landing(a, 0, b), LandingResult::kAppliedAroundVertex) << a << "->" << b;
      EXPECT_EQ(est.face(), b);
      EXPECT_EQ(est.flops(), 2u);
      EXPECT_EQ(est.vertex_landings(), 1u);
      const D3 c = roller.centroid();
      EXPECT_NEAR(est.x_m(), c.x, 1e-5) << a << "->" << b;
      EXPECT_NEAR(est.y_m(), c.y, 1e-5) << a << "->" << b;
      const D3 u = roller.world[1] - roller.world[0];
      const Vec3f e = est.start_from_body() * (node_position_rods(1) - node_position_rods(0));
      EXPECT_NEAR(wrap_angle_rad(std::atan2(e.y, e.x) - static_cast<float>(std::atan2(u.y, u.x))),
                  0.0f, 1e-4f);
    }
  }
  EXPECT_EQ(pairs, 20 * 6) << "each face meets 6 faces at a single vertex";
}

TEST(OdometryEstimate, UnexplainedLandingsMoveOnlyTheFaceAndAreCounted) {
  OdometryEstimate est(table(), 1.5f);
  EXPECT_EQ(est.on_landing(0, 0, table().step(0, 0).new_face), LandingResult::kNotStarted);
  est.reset(0);
  // A face sharing no vertex with face 0.
  int far = -1;
  for (int f = 0; f < topo::kFaces && far < 0; ++f) {
    bool touches = false;
    for (const int n : topo::kFaceList[0].nodes) touches = touches || topo::kFaceList[f].has(n);
    if (!touches) far = f;
  }
  ASSERT_GE(far, 0);
  EXPECT_EQ(est.on_landing(0, 0, far), LandingResult::kNotAdjacent);
  EXPECT_EQ(est.face(), far);
  EXPECT_EQ(est.yaw_rad(), 0.0f);
  EXPECT_EQ(est.x_m(), 0.0f);
  // From a face other than the one held.
  const FlopStep& s = table().step(0, 0);
  EXPECT_EQ(est.on_landing(0, 0, s.new_face), LandingResult::kOldFaceMismatch);
  EXPECT_EQ(est.face(), s.new_face);
  EXPECT_EQ(est.unexplained_landings(), 2u);
  EXPECT_EQ(est.flops(), 0u);
  EXPECT_EQ(est.on_landing(-1, 0, 3), LandingResult::kBadArgument);
  EXPECT_EQ(est.on_landing(0, 3, 3), LandingResult::kBadArgument);
  EXPECT_EQ(est.on_landing(0, 0, topo::kFaces), LandingResult::kBadArgument);
  EXPECT_EQ(est.face(), s.new_face);
  // A flop from the face held is taken again.
  EXPECT_EQ(est.on_landing(s.new_face, 0, table().step(s.new_face, 0).new_face),
            LandingResult::kApplied);
  EXPECT_EQ(est.flops(), 1u);
  est.reset(0);
  EXPECT_EQ(est.unexplained_landings(), 0u);
}

TEST(OdometryEstimate, AFlopOverANonCableSideIsFollowedToo) {
  // A tumble over DF is not a flop state, but it is a motion of the rigid body like any other.
  for (int f = 0; f < topo::kFaces; ++f) {
    if (topo::kFaceList[f].kind != topo::FaceKind::kOpen) continue;
    const FlopStep& s = table().step(f, 2);
    Roller roller;
    roller.start(f);
    roller.flop_to(s.new_face);
    const D3 c = roller.centroid();
    EXPECT_NEAR(s.step_x_rods, c.x, 1e-5);
    EXPECT_NEAR(s.step_y_rods, c.y, 1e-5);
  }
}

TEST(OdometryEstimate, ALandingDoesNotAllocate) {
  OdometryEstimate est(table(), 1.5f);
  est.reset(0);
  {
    const test::alloc::CountingWindow window;
    for (int i = 0; i < 100; ++i) {
      const int next = table().step(est.face(), i % 2).new_face;
      EXPECT_TRUE(applied(est.on_landing(est.face(), i % 2, next)));
    }
    (void)est.on_landing(0, 2, 5);
    (void)est.start_from_body();
  }
  EXPECT_EQ(test::alloc::allocations.load(), 0);
  EXPECT_EQ(est.flops(), 100u);
}

TEST(WrapAngle, KeepsAnglesInMinusPiToPi) {
  constexpr float kPiF = std::numbers::pi_v<float>;
  EXPECT_NEAR(wrap_angle_rad(3 * kPiF), kPiF, 1e-5f);
  EXPECT_NEAR(wrap_angle_rad(-kPiF), kPiF, 1e-5f);
  EXPECT_NEAR(wrap_angle_rad(0.5f + 4 * kPiF), 0.5f, 1e-5f);
  EXPECT_NEAR(wrap_angle_rad(-0.5f - 4 * kPiF), -0.5f, 1e-5f);
}

}  // namespace
}  // namespace sb::fw::nav
