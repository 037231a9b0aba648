#pragma once
// The timeline's marks, found in a run: flops (a new resting face, by the runners' own rule),
// recoveries, intervals in which some live board names no face, boards lost and back, and the
// faults the config injected (impulses, stuck motors, broken cables).
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "tools/replay/run_table.hpp"

namespace sb::replay {

struct Marker {
  double start_s = 0.0;  // since the first row
  double end_s = 0.0;    // == start_s for an event
  std::string kind;      // flop, recovery, unknown, board, fault
  std::string label;
};

// Where the page's clock starts, in the CSV's time: the release (meta's release_time_s), or the
// first row for a trajectory without one.
double run_start_s(const RunTable& run, const nlohmann::json& meta);

// meta: the trajectory's .meta.json, or null. Times from run_start_s.
std::vector<Marker> find_markers(const RunTable& run, const nlohmann::json& meta);

}  // namespace sb::replay
