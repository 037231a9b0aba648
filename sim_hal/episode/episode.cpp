#include "sim_hal/episode/episode.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>

#include "firmware/topology/geometry.hpp"
#include "sim_hal/episode/random_commands.hpp"
#include "sim_hal/episode/trajectory_logger.hpp"
#include "sim_hal/virtual_robot.hpp"

namespace sb::sim {
namespace {

constexpr double kCommandInterval_s = 1.0;
constexpr double kMaxSettle_s = 5.0;

}  // namespace

EpisodeSummary run_episode(const SimConfig& config, std::uint64_t seed, double duration_s,
                           const std::string& trajectory_path, double trajectory_rate_hz) {
  VirtualRobot robot(config, seed);
  std::unique_ptr<TrajectoryLogger> log;
  if (!trajectory_path.empty()) {
    log = std::make_unique<TrajectoryLogger>(trajectory_path, trajectory_rate_hz,
                                             config.control_rate_hz);
    log->write_row(robot);
  }
  EpisodeSummary summary;
  summary.settled = robot.settle(kMaxSettle_s, VirtualRobot::kRestSpeedMps, [&] {
    if (log) log->record(robot);
  });

  RandomCommands commands(config, seed, kCommandInterval_s);
  summary.start_com_m = robot.com();
  const double start_s = robot.time_s();
  const long periods = std::lround(duration_s * config.control_rate_hz);
  double tension_sum_N = 0.0;
  long tension_samples = 0;
  for (long k = 0; k < periods; ++k) {
    commands.update(robot);
    robot.step_control_period();
    if (log) log->record(robot);
    for (int c = 0; c < topo::kCables; ++c) {
      const CableState s = robot.cable(c);
      if (s.broken) continue;
      tension_sum_N += s.tension_N;
      ++tension_samples;
      summary.max_tension_N = std::max(summary.max_tension_N, s.tension_N);
    }
  }
  summary.duration_s = robot.time_s() - start_s;
  summary.final_com_m = robot.com();
  const Vec3 moved = summary.final_com_m - summary.start_com_m;
  summary.displacement_m = std::hypot(moved.x, moved.y);
  summary.mean_tension_N =
      tension_samples > 0 ? tension_sum_N / static_cast<double>(tension_samples) : 0.0;
  summary.face_down = robot.face_down();
  summary.contacts = robot.contact_bits();
  summary.rod_contacts = robot.rod_contact_stats();
  return summary;
}

BenchResult run_bench(const SimConfig& config, double duration_s, std::uint64_t seed) {
  SimConfig flat = config;
  flat.terrain.kind = TerrainKind::kFlat;
  VirtualRobot robot(flat, seed);
  RandomCommands commands(flat, seed, kCommandInterval_s);
  const long periods = std::lround(duration_s * flat.control_rate_hz);
  const auto t0 = std::chrono::steady_clock::now();
  for (long k = 0; k < periods; ++k) {
    commands.update(robot);
    robot.step_control_period();
  }
  const auto t1 = std::chrono::steady_clock::now();
  BenchResult r;
  r.steps = robot.physics_steps();
  const double wall_s = std::chrono::duration<double>(t1 - t0).count();
  r.us_per_step = r.steps > 0 ? wall_s * 1e6 / static_cast<double>(r.steps) : 0.0;
  r.real_time_factor = wall_s > 0.0 ? robot.time_s() / wall_s : 0.0;
  return r;
}

}  // namespace sb::sim
