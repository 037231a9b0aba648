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

// meta: the trajectory's .meta.json, or null.
std::vector<Marker> find_markers(const RunTable& run, const nlohmann::json& meta);

}  // namespace sb::replay
