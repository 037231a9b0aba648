#pragma once
// The JSON form of a closed-loop run summary, shared by run and the experiments.
#include <nlohmann/json.hpp>
#include <string>

#include "sim_hal/lockstep/lockstep_runner.hpp"
#include "tools/cli/figures_json.hpp"

namespace sb::cli {

nlohmann::json to_json(const sim::RunSummary& s);

// The figures of figures_json.hpp as one plain line, for the person watching a run.
std::string figures_line(const sim::RunFigures& f);

}  // namespace sb::cli
