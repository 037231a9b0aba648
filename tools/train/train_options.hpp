#pragma once
// Everything that defines a training run (and so goes into its checkpoint and its pool file).
// Defaults are the paper's where it gives one (§V: 50 teams, 60 s, keep half); the rest are
// documented choices (tools/train/README.md).
#include <cstdint>
#include <string>
#include <vector>

#include "tools/train/episode_spec.hpp"
#include "tools/train/sine_team.hpp"

namespace sb::train {

enum class ControllerKind { kFlop, kSine };

std::string controller_name(ControllerKind kind);
ControllerKind parse_controller(const std::string& name);  // throws std::invalid_argument

struct TrainOptions {
  ControllerKind controller = ControllerKind::kFlop;
  int generations = 30;
  int teams = 50;               // per generation, paper §V
  int population = 20;          // per role; the paper does not say
  double keep_fraction = 0.5;   // paper §V: each population eliminates half
  double sigma_fraction = 0.1;  // of each gene's range (5 cm of rest length)
  std::uint64_t seed = 1;
  int validation_episodes = 8;
  EpisodeConfig episode;
  SineRanges sine;
  // Flop: every population starts around this team (train --from-pool: a pool's two targets
  // per role, role by role; member 0 the team itself, the others mutated from it) instead of
  // uniformly at random, so a pool can be trained on under a new measure. Empty: at random.
  std::vector<std::vector<double>> initial_team;
  std::string initial_pool;  // the file initial_team was read from and its CRC, for the record
  std::string command;       // the command line, recorded in outputs

  // Throws std::invalid_argument naming the first bad option ("--teams: must be >= 1").
  void validate() const;
};

// JSON object text; round-trips every field exactly (sim config included).
std::string to_json_text(const TrainOptions& options);
TrainOptions parse_train_options(const std::string& json_text);

}  // namespace sb::train
