#include "tools/cli/run_summary_json.hpp"

#include "firmware/safety/fault_word.hpp"

namespace sb::cli {

nlohmann::json to_json(const sim::RunSummary& s) {
  return {
      {"duration_s", s.duration_s},
      {"progress_toward_goal_m", s.progress_toward_goal_m},
      {"speed_toward_goal_m_per_min", s.speed_toward_goal_m_per_min},
      {"displacement_m", s.displacement_m},
      {"targets_reached", s.targets_reached},
      {"flops", s.flops},
      {"max_tension_N", s.max_tension_N},
      {"mean_tension_N", s.mean_tension_N},
      {"share_over_stall_tension", s.share_over_stall_tension},
      {"state_accuracy", s.state_accuracy},
      {"rest_cycles", s.rest_cycles},
      {"disagreement_cycles", s.disagreement_cycles},
      {"longest_disagreement_cycles", s.longest_disagreement_cycles},
      {"faults", s.faults},
      {"cycles", s.cycles},
      {"bus_frames", s.bus_frames},
      {"bus_load", s.bus_load},
      {"final_position_m", {s.final_x_m, s.final_y_m}},
  };
}

}  // namespace sb::cli
