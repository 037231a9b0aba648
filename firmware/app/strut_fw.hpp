#pragma once
// The strut-fw process: opens the bus and the store, wires StrutNode to the CAN drive bank and
// endcap sensors, and runs it at 100 Hz until its duration is over or a signal asks it to stop.
#include <cstdio>

#include "firmware/app/args.hpp"
#include "firmware/strut_node.hpp"
#include "hal/signature_verifier.hpp"

namespace sb::fw::app {

// Returns the process exit status (see main.cpp). config: the defaults, or --config's.
int run_strut_fw(const StrutFwArgs& args, const FirmwareConfig& config);

// Stored pools must be signed by the robot key compiled into this image
// (policies/generated_key.hpp) or the second key its store holds. Before node.init().
void trust_robot_key(StrutNode& node, const hal::SignatureVerifier& verifier);

// After init(): one line on `log` when the store held something the board refused, so a log says
// at once why the board runs another pool.
void report_pool(const StrutTelemetry& telemetry, std::FILE* log);

// After init(): one line on `log` when the board starts stopped by its safety record (latched
// before the restart, missing, damaged, or no store), or keeps it in RAM (--volatile-safety).
void report_safety(const StrutTelemetry& telemetry, const StrutFwArgs& args, std::FILE* log);

}  // namespace sb::fw::app
