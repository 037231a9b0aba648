#pragma once
// What a trajectory CSV leaves out and its replay needs, written beside it as JSON
// (trajectory.csv -> trajectory.meta.json): the simulator config (rod size, stall tension, the
// injected faults), the ground's height field, the targets and their radius, and the simulated
// time of release (the end of settling: where the run's own clock starts, as the fault times and
// `--kill` count from the robot's clock and the run's).
#include <array>
#include <string>
#include <vector>

#include "sim_hal/config/sim_config.hpp"

namespace sb::sim {

// "dir/run.csv" -> "dir/run.meta.json"; a path without ".csv" gets ".meta.json" appended.
std::string trajectory_meta_path(const std::string& csv_path);

// Throws std::runtime_error with one line when the file cannot be written.
void write_trajectory_meta(const std::string& csv_path, const SimConfig& config,
                           const std::vector<std::array<double, 2>>& targets_m,
                           double reach_radius_m, double release_time_s);

}  // namespace sb::sim
