#pragma once
// The JSON form of a closed-loop run summary, shared by run and the experiments.
#include <nlohmann/json.hpp>
#include <string>

#include "sim_hal/lockstep/lockstep_runner.hpp"

namespace sb::cli {

nlohmann::json to_json(const sim::RunSummary& s);

// The figures that see every stop (sim_hal/lockstep/run_figures.hpp), under the same keys in
// every summary that has them: run, hil serve / hil run (and so the demo), training validation
// and the sweeps. Adds them to `out`, an object.
void add_figures(const sim::RunFigures& f, nlohmann::json& out);

// The same figures as one human line, e.g. for the end of a run's progress output.
std::string figures_line(const sim::RunFigures& f);

}  // namespace sb::cli
