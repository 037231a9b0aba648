#pragma once
// One self-contained HTML page: the template (page/replay.html) with its style, its script, the
// run's data and three.js (the npm package's build, verified by CMake) written into it.
#include <nlohmann/json.hpp>
#include <string>

namespace sb::replay {

// Reads the page's files from the directories the build recorded. Throws std::runtime_error with
// one line when one is missing.
std::string render_page(const nlohmann::json& data);

}  // namespace sb::replay
