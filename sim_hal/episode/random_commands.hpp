#pragma once
// The demo and benchmark driver: every interval, each muscle gets a new target drawn uniformly
// from the commandable range. Seeded, so an episode stays a pure function of (config, seed).
#include "sim_hal/util/rng.hpp"
#include "sim_hal/virtual_robot.hpp"

namespace sb::sim {

class RandomCommands {
 public:
  RandomCommands(const SimConfig& config, std::uint64_t seed, double interval_s);
  // Call once per control period; issues new targets when an interval has passed.
  void update(VirtualRobot& robot);

 private:
  Rng rng_;
  double min_m_;
  double max_m_;
  double interval_s_;
  double next_s_ = 0.0;
};

}  // namespace sb::sim
