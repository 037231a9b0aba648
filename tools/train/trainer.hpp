#pragma once
// The training loop of one controller: per generation, form teams, evaluate them in parallel,
// shape and select; at the end, pick the pool to keep on a fixed validation set. Everything that
// is computed depends only on the options and the seed, never on the thread count or timing.
#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "tools/train/coevolution.hpp"
#include "tools/train/rng.hpp"
#include "tools/train/team_result.hpp"
#include "tools/train/train_options.hpp"

namespace sb::train {

using TeamGenes = std::vector<std::vector<double>>;  // [population][gene]

struct GenerationStats {
  int generation = 0;         // 0-based
  std::int64_t episodes = 0;  // evaluated so far, this generation included
  double best_fitness_m = 0.0;
  double mean_fitness_m = 0.0;
  double median_fitness_m = 0.0;
  double best_speed_m_per_min = 0.0;  // of this generation's best team
};

struct BestTeam {
  TeamGenes genes;
  double fitness_m = -std::numeric_limits<double>::infinity();
  int generation = -1;
  int team = -1;
};

// Everything a checkpoint holds besides the options.
struct TrainState {
  int generations_done = 0;
  TrainRng rng{0};
  std::vector<Population> populations;
  std::vector<GenerationStats> curve;
  BestTeam best_seen;
};

struct Candidate {
  std::string name;  // "best-shaped" (each population's best member) or "best-seen"
  TeamGenes genes;
  double fitness_m = 0.0;  // mean over the validation episodes
  double speed_m_per_min = 0.0;
  std::vector<TeamResult> episodes;
};

struct Validation {
  Candidate chosen;
  Candidate other;
};

CoevolutionParams coevolution_params(const TrainOptions& options);

// One episode of one team: the pure function distributed training will call.
TeamResult evaluate_team(const TrainOptions& options, const TeamGenes& genes,
                         const EpisodeSpec& spec);

class Trainer {
 public:
  using EpisodeDone = std::function<void(int done, int total)>;

  // A fresh run: populations initialised from the seed.
  explicit Trainer(TrainOptions options);
  // Continues from a checkpoint's state.
  Trainer(TrainOptions options, TrainState state);

  bool finished() const { return state_.generations_done >= options_.generations; }
  // Resume may extend (or shorten) a run; nothing else in the options may change.
  void set_generations(int generations) { options_.generations = generations; }

  GenerationStats run_generation(int threads, const EpisodeDone& on_episode = nullptr);
  // Re-evaluates the best-shaped team and the best team seen on the validation set and returns
  // the better (ties: best-shaped).
  Validation validate(int threads, const EpisodeDone& on_episode = nullptr) const;

  const TrainOptions& options() const { return options_; }
  TrainState state() const;
  const Coevolution& coevolution() const { return coevolution_; }

 private:
  TrainOptions options_;
  Coevolution coevolution_;
  TrainState state_;  // populations live in coevolution_ while running
};

}  // namespace sb::train
