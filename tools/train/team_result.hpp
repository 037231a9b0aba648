#pragma once
// What one episode of one team scored.
#include "sim_hal/lockstep/run_figures.hpp"

namespace sb::train {

struct TeamResult {
  // The number evolution maximises: metres toward the goal (flop and roll) or metres in any
  // direction (sine baseline, as the paper scores it).
  double fitness_m = 0.0;
  double speed_m_per_min = 0.0;  // fitness_m per minute of episode
  double progress_toward_goal_m = 0.0;
  double displacement_m = 0.0;
  int flops = 0;
  double max_tension_N = 0.0;
  double share_over_stall_tension = 0.0;
  // Stops, recoveries and outcome of a closed-loop (flop) episode; the sine baseline has none.
  bool has_figures = false;
  sim::RunFigures figures;
};

// Flop-and-roll fitness: metres toward the goal, scaled by the share of the episode within the
// stall tension when that is asked for. Only forward progress is scaled, so straining the cables
// never makes going the wrong way look better.
constexpr double flop_fitness_m(double progress_m, double share_over_stall, bool penalise) {
  if (!penalise || progress_m <= 0.0) return progress_m;
  return progress_m * (1.0 - share_over_stall);
}

}  // namespace sb::train
