#pragma once
// One training run into an output directory: checkpoint, learning-curve CSV and PNG after every
// generation; at the end the validated result (pool file for flop and roll, sine parameters for
// the baseline) and result.json.
//
//   DIR/checkpoint.json   resume from here (--resume DIR)
//   DIR/curve.csv, curve.png, curve.gp
//   DIR/pool.json         flop: the chosen pool, a superball-pool/1 file (origin kind "evolved")
//   DIR/sine.json         sine: the chosen 24 waves
//   DIR/result.json       validation of both candidates, wall time, episodes per second
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>

#include "tools/train/trainer.hpp"

namespace sb::train {

struct GenerationTiming {
  double wall_s = 0.0;  // of this generation
  double episodes_per_s = 0.0;
  double eta_s = 0.0;  // for the remaining generations, at this generation's rate
};

struct RunHooks {
  std::function<void(int done, int total)> on_episode;  // within the running generation
  std::function<void(const GenerationStats&, const GenerationTiming&)> on_generation;
  std::function<void(int done, int total)> on_validation;  // validation episodes
  std::function<void(const std::string&)> on_warning;      // e.g. gnuplot missing
};

struct RunReport {
  Validation validation;
  std::vector<GenerationStats> curve;
  double wall_s = 0.0;            // this invocation's, validation included
  double training_wall_s = 0.0;   // this invocation's generations only
  std::int64_t episodes_run = 0;  // by this invocation, validation excluded
  double episodes_per_s = 0.0;    // training episodes of this invocation per wall second
  std::filesystem::path result;   // pool.json or sine.json
};

RunReport train_into(Trainer& trainer, const std::filesystem::path& out_dir, int threads,
                     const RunHooks& hooks = {});

// Over a candidate's validation episodes (flop only: the sine baseline has no figures).
struct ValidationStops {
  bool measured = false;
  int episodes_with_long_stop = 0;  // a stop longer than sim::kLongestAllowedStop_s
  double longest_without_state_change_s = 0.0;
  double unknown_state_s = 0.0;     // summed
  sim::RecoveryStats recoveries{};  // summed
};
ValidationStops validation_stops(const std::vector<TeamResult>& episodes);

// The human-facing words of a controller's fitness, for plots and logs.
std::string speed_label(ControllerKind kind);

}  // namespace sb::train
