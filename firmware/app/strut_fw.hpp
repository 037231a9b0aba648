#pragma once
// The strut-fw process: opens the bus and the store, wires StrutNode to the CAN drive bank and
// endcap sensors, and runs it at 100 Hz until its duration is over or a signal asks it to stop.
#include "firmware/app/args.hpp"

namespace sb::fw::app {

// Returns the process exit status (see main.cpp).
int run_strut_fw(const StrutFwArgs& args);

}  // namespace sb::fw::app
