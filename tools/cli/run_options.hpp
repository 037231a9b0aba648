#pragma once
// Options of the closed-loop verbs (run, experiments): pool, targets, start, faults, seed.
#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "sim_hal/lockstep/lockstep_runner.hpp"
#include "tools/cli/sim_options.hpp"

namespace sb::cli {

// "X,Y" or "X,Y;X,Y;..." in metres. Throws std::runtime_error naming the bad part.
std::vector<sim::Target> parse_targets(const std::string& text);

struct ClosedLoopOptions {
  SimOptions sim;
  std::string pool_path;             // empty: the pool compiled into the firmware
  std::string firmware_config_path;  // a strut-fw --config file for all six; empty: defaults
  std::string targets = "100,0";
  double duration_s = 60.0;
  double settle_s = sim::RunOptions{}.settle_s;  // the lockstep runner owns it
  double reach_radius_m = sim::RunOptions{}.reach_radius_m;
  std::uint64_t seed = 1;
  int start_face = -1;  // -1: the config's
  double yaw_rad = 0.0;
  bool yaw_given = false;
  double drop_probability = 0.0;
  double late_probability = 0.0;  // --bus-delay
  bool jitter = false;
  std::vector<std::string> kills;  // STRUT@T[-RESTART_T], see kill_spec.hpp

  void add_to(CLI::App& cmd);
  sim::RunOptions resolve() const;
};

}  // namespace sb::cli
