#pragma once
// What one episode of one team scored.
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
};

}  // namespace sb::train
