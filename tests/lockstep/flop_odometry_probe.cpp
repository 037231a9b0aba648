// Not a test: how far flop odometry (firmware/navigation) drifts from the simulator's ground truth
// on a closed-loop run with the built-in pool. Each change of board 0's face estimate (what a board
// would feed it: the face is named once three new endcaps touch) is a landing; at every landing
// the estimate's yaw and position are compared with that face's true ground frame in the start
// face's. PROBE_VERBOSE=1 prints each landing.
//   flop_odometry_probe [START_FACE] [DURATION_S] [GOAL_X_M,GOAL_Y_M] [SEED]
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <string>

#include "firmware/navigation/odometry_estimate.hpp"
#include "firmware/strut_node.hpp"
#include "policies/generated_pool.hpp"
#include "sim_hal/lockstep/lockstep_runner.hpp"
#include "sim_hal/virtual_robot.hpp"

namespace {

using sb::sim::Mat3;
using sb::sim::transposed;
using sb::sim::Vec3;
using sb::sim::operator*;

Mat3 from_f(const sb::fw::Mat3f& m) {
  Mat3 out{};
  for (int r = 0; r < 3; ++r) {
    out[r] = {m.rows[r].x, m.rows[r].y, m.rows[r].z};
  }
  return out;
}
Vec3 centroid(const sb::sim::VirtualRobot& robot, int face) {
  const auto& k = sb::topo::kFaceList[face].nodes;
  return (1.0 / 3.0) *
         (robot.node_position(k[0]) + robot.node_position(k[1]) + robot.node_position(k[2]));
}

struct Truth {
  double x_m = 0.0;
  double y_m = 0.0;
  double yaw_rad = 0.0;
};

}  // namespace

int main(int argc, char** argv) {
  sb::sim::RunOptions o;
  o.sim.start.face_down = argc > 1 ? std::atoi(argv[1]) : 0;
  o.duration_s = argc > 2 ? std::atof(argv[2]) : 60.0;
  if (argc > 3) {
    const std::string goal = argv[3];
    const auto comma = goal.find(',');
    o.targets = {{std::stod(goal.substr(0, comma)), std::stod(goal.substr(comma + 1))}};
  }
  o.seed = argc > 4 ? std::strtoull(argv[4], nullptr, 10) : 1;
  o.pool = sb::policies::kBuiltinPool;

  const sb::fw::nav::FlopOdometryTable table;
  sb::fw::nav::OdometryEstimate est(table, static_cast<float>(o.sim.rod.length_m));
  Mat3 start_from_world{};
  Vec3 origin{};
  int face = -1;
  double max_yaw_err_deg = 0.0;
  double max_pos_err_m = 0.0;
  Truth truth;

  const auto truth_now = [&](const sb::sim::VirtualRobot& robot, int f) {
    const Vec3 c = start_from_world * (centroid(robot, f) - origin);
    const Mat3 m = start_from_world * robot.world_from_body() *
                   transposed(from_f(sb::fw::nav::face_ground_frame(f)));
    return Truth{c.x, c.y, std::atan2(m[1][0], m[0][0])};
  };

  sb::sim::run_closed_loop(o, [&](const sb::sim::LockstepRunner& runner) {
    const sb::sim::VirtualRobot& robot = runner.robot();
    const int now = runner.node(0).telemetry().face.face;
    if (now == sb::fw::kNoFace) return;
    if (face < 0) {
      face = now;
      est.reset(face);
      // The start frame: the start face's ground frame as the robot lies on it.
      const Mat3 world_from_start =
          robot.world_from_body() * transposed(from_f(sb::fw::nav::face_ground_frame(face)));
      start_from_world = transposed(world_from_start);
      origin = centroid(robot, face);
      return;
    }
    if (now == face) return;
    // The edge aimed for only labels the result; the two faces decide the motion.
    const int slot = sb::fw::nav::shared_edge_slot(face, now);
    est.on_landing(face, slot >= 0 ? slot : 0, now);
    face = now;
    truth = truth_now(robot, face);
    const double yaw_err_deg =
        std::fabs(std::remainder(est.yaw_rad() - truth.yaw_rad, 2 * std::numbers::pi)) * 180 /
        std::numbers::pi;
    const double pos_err_m = std::hypot(est.x_m() - truth.x_m, est.y_m() - truth.y_m);
    if (std::getenv("PROBE_VERBOSE") != nullptr) {
      std::printf("t %.2f face %d: est yaw %.1f (%.2f, %.2f) truth yaw %.1f (%.2f, %.2f)\n",
                  robot.time_s(), face, est.yaw_rad() * 180 / std::numbers::pi, est.x_m(),
                  est.y_m(), truth.yaw_rad * 180 / std::numbers::pi, truth.x_m, truth.y_m);
    }
    max_yaw_err_deg = std::max(max_yaw_err_deg, yaw_err_deg);
    max_pos_err_m = std::max(max_pos_err_m, pos_err_m);
  });
  std::printf(
      "start face %d, %.0f s: %u flops (%u around a vertex, %u unexplained), rolled %.2f m; at "
      "the last landing "
      "yaw error %.2f deg, position error %.3f m; worst over the run %.2f deg, %.3f m\n",
      o.sim.start.face_down, o.duration_s, est.flops(), est.vertex_landings(),
      est.unexplained_landings(), std::hypot(truth.x_m, truth.y_m),
      std::fabs(std::remainder(est.yaw_rad() - truth.yaw_rad, 2 * std::numbers::pi)) * 180 /
          std::numbers::pi,
      std::hypot(est.x_m() - truth.x_m, est.y_m() - truth.y_m), max_yaw_err_deg, max_pos_err_m);
  return 0;
}
