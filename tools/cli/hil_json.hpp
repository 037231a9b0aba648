#pragma once
// JSON of the HIL robot server's summary, shared by `hil serve` and `hil run`.
#include <nlohmann/json.hpp>

#include "sim_hal/hil/robot_server.hpp"

namespace sb::cli {

nlohmann::json to_json(const sim::hil::ServerSummary& s);

}  // namespace sb::cli
