#pragma once
// The --kill option of `run` and `hil run`: STRUT@T[-RESTART_T], seconds of run time. One parser,
// so both commands accept exactly the same text.
#include <string>

#include "sim_hal/lockstep/lockstep_runner.hpp"

namespace sb::cli {

// STRUT is 0..kRods-1, T >= 0, RESTART_T > T; nothing may follow. Throws std::runtime_error (one
// line naming the text) otherwise.
sim::BoardKill parse_kill_spec(const std::string& text);

}  // namespace sb::cli
