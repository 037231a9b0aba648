#pragma once
// Everything the replay page shows, from one run: the trajectory packed into little-endian typed
// arrays (base64), the metadata beside it, the summary's outcome, the timeline's markers.
#include <nlohmann/json.hpp>
#include <string>

namespace sb::replay {

struct RunFiles {
  std::string csv;      // the trajectory
  std::string meta;     // its .meta.json, "" when absent (older runs, `sim episode`)
  std::string summary;  // summary.json beside it, "" when absent
  std::string title;    // the run directory's name
};

// RUN_DIR (holding trajectory.csv) or the CSV itself. Throws std::runtime_error with one line.
RunFiles find_run_files(const std::string& run_dir_or_csv);

nlohmann::json build_replay_data(const RunFiles& files);

}  // namespace sb::replay
