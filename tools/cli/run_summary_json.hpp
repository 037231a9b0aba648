#pragma once
// The JSON form of a closed-loop run summary, shared by run and the experiments.
#include <nlohmann/json.hpp>

#include "sim_hal/lockstep/lockstep_runner.hpp"

namespace sb::cli {

nlohmann::json to_json(const sim::RunSummary& s);

}  // namespace sb::cli
