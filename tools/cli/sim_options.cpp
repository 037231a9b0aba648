#include "tools/cli/sim_options.hpp"

namespace sb::cli {

void SimOptions::add_to(CLI::App& cmd) {
  cmd.add_option("--config", config_path, "simulator config (JSON); defaults when omitted")
      ->check(CLI::ExistingFile);
  cmd.add_option("--set", overrides, "override a config key, e.g. --set motor.speed_mps=0.3")
      ->type_name("KEY=VALUE");
}

sim::SimConfig SimOptions::resolve() const {
  sim::SimConfig config =
      config_path.empty() ? sim::SimConfig{} : sim::load_sim_config(config_path);
  for (const std::string& o : overrides) sim::apply_override(config, o);
  sim::validate(config);
  return config;
}

}  // namespace sb::cli
