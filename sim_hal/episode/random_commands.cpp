#include "sim_hal/episode/random_commands.hpp"

#include "firmware/topology/geometry.hpp"

namespace sb::sim {

RandomCommands::RandomCommands(const SimConfig& config, std::uint64_t seed, double interval_s)
    : rng_(seed, RngStream::kEpisodeCommands),
      min_m_(config.motor.min_rest_length_m),
      max_m_(config.motor.max_rest_length_m),
      interval_s_(interval_s) {}

void RandomCommands::update(VirtualRobot& robot) {
  if (robot.time_s() + 1e-9 < next_s_) return;
  for (int c = 0; c < topo::kCables; ++c)
    robot.command_rest_length(c, rng_.uniform(min_m_, max_m_));
  next_s_ += interval_s_;
}

}  // namespace sb::sim
