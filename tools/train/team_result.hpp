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

// The stop penalty (train --penalise-stops): forward progress scaled by bound / longest stop when
// the episode's longest time without a state change exceeds the bound (a 10 s stop against a 5 s
// bound halves it), so pools that perch and fall back lose to ones that keep rolling.
constexpr double stop_penalised_m(double fitness_m, double longest_stop_s, double bound_s) {
  if (fitness_m <= 0.0 || longest_stop_s <= bound_s) return fitness_m;
  return fitness_m * bound_s / longest_stop_s;
}

// The unknown penalty (train --penalise-unknown): forward progress scaled by the square of the
// share of the episode in which every board named a face. A flop that throws the robot off its
// face costs a recovery's seconds each time it happens, not only when two in a row make a stop
// over the bound, so evolution selects against the failed flops themselves (13 % of the time
// unknown: 0.76 of the progress; 3 %: 0.94).
constexpr double unknown_penalised_m(double fitness_m, double unknown_s, double episode_s) {
  if (fitness_m <= 0.0 || !(episode_s > 0.0)) return fitness_m;
  double known = 1.0 - unknown_s / episode_s;
  if (!(known > 0.0)) known = 0.0;
  if (known > 1.0) known = 1.0;
  return fitness_m * known * known;
}

}  // namespace sb::train
