#include "tools/cli/run_summary_json.hpp"

#include <cstdio>
#include <string>

#include "firmware/safety/fault_word.hpp"

namespace sb::cli {

std::string figures_line(const sim::RunFigures& f) {
  int started = 0;
  int succeeded = 0;
  int gave_up = 0;
  for (const sim::RecoveryTally& t : f.recoveries) {
    started += t.started;
    succeeded += t.succeeded;
    gave_up += t.gave_up;
  }
  char line[400];
  std::snprintf(line, sizeof line,
                "%s: %s | unknown state %.1f s, longest without a state change %.1f s, longest "
                "still %.1f s, recoveries %d (%d succeeded, %d gave up)",
                std::string(sim::outcome_name(f.outcome)).c_str(), f.outcome_detail.c_str(),
                f.stops.unknown_state_s, f.stops.longest_without_state_change_s,
                f.stops.longest_still_s, started, succeeded, gave_up);
  return line;
}

nlohmann::json to_json(const sim::RunSummary& s) {
  nlohmann::json j = {
      {"duration_s", s.duration_s},
      {"progress_toward_goal_m", s.progress_toward_goal_m},
      {"speed_toward_goal_m_per_min", s.speed_toward_goal_m_per_min},
      {"displacement_m", s.displacement_m},
      {"flops", s.flops},
      {"rod_contacts", s.rod_contacts},
      {"min_rod_clearance_m", s.min_rod_clearance_m},
      {"max_tension_N", s.max_tension_N},
      {"mean_tension_N", s.mean_tension_N},
      {"share_over_stall_tension", s.share_over_stall_tension},
      {"state_accuracy", s.state_accuracy},
      {"rest_cycles", s.rest_cycles},
      {"faceless_rest_cycles", s.faceless_rest_cycles},
      {"disagreement_cycles", s.disagreement_cycles},
      {"longest_disagreement_cycles", s.longest_disagreement_cycles},
      {"faults", s.faults},
      {"cycles", s.cycles},
      {"bus_frames", s.bus_frames},
      {"bus_load", s.bus_load},
      {"final_position_m", {s.final_x_m, s.final_y_m}},
  };
  add_figures(s.figures, j);
  return j;
}

}  // namespace sb::cli
