#pragma once
// The simulator options every verb shares: a config file and dotted key=value overrides.
#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "sim_hal/config/sim_config.hpp"

namespace sb::cli {

struct SimOptions {
  std::string config_path;
  std::vector<std::string> overrides;

  void add_to(CLI::App& cmd);
  // The default config, then the file, then the overrides in order. Throws with one clear line.
  sim::SimConfig resolve() const;
};

}  // namespace sb::cli
