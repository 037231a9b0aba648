#pragma once
// The live one-line view of a HIL run: time, position, distance to the target, each board's
// face/flop state (and fault word when set; R1-R4 while recovering, by fw::RecoveryKind, G when
// it gave up), missed deadlines and bus load.
#include <string>

#include "sim_hal/hil/robot_server.hpp"

namespace sb::cli {

std::string hil_status_text(const sim::hil::ServerSnapshot& s, double bus_load);

}  // namespace sb::cli
