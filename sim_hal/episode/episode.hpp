#pragma once
// Whole runs of the virtual robot: the demo episode (random commands, optional CSV trajectory)
// and the throughput benchmark.
#include <cstdint>
#include <string>

#include "sim_hal/config/sim_config.hpp"
#include "sim_hal/physics/rod_contact_stats.hpp"
#include "sim_hal/vec3.hpp"

namespace sb::sim {

struct EpisodeSummary {
  double duration_s = 0.0;  // commanded part, after the drop has settled
  bool settled = false;     // the drop came to rest before the commands started
  Vec3 start_com_m{};       // when the commands started
  Vec3 final_com_m{};
  double displacement_m = 0.0;  // horizontal distance from start_com_m to final_com_m
  double mean_tension_N =
      0.0;  // over all unbroken cables and control periods of the commanded part
  double max_tension_N = 0.0;
  int face_down = -1;            // at the end
  std::uint16_t contacts = 0;    // the last sampled contact word
  RodContactStats rod_contacts;  // over the whole episode, drop included
};

struct BenchResult {
  double us_per_step = 0.0;       // wall time per physics step, cable forces and sensing included
  double real_time_factor = 0.0;  // simulated seconds per wall second
  std::uint64_t steps = 0;
};

// Drops the robot as config.start says, lets it settle (at most 5 s, not counted in duration_s),
// then runs duration_s with every muscle given a new random target each second. Writes the whole
// run, drop included, to trajectory_path at trajectory_rate_hz unless the path is empty.
EpisodeSummary run_episode(const SimConfig& config, std::uint64_t seed, double duration_s,
                           const std::string& trajectory_path = "",
                           double trajectory_rate_hz = 100.0);

// The same commanded motion on flat ground for duration_s, timed with steady_clock from the
// release (construction excluded). Wall time is only measured, never fed back into the run.
BenchResult run_bench(const SimConfig& config, double duration_s, std::uint64_t seed);

}  // namespace sb::sim
