#pragma once
// The --drive-fault option of `hil run --drives cia402`: which virtual CiA 402 drive misbehaves,
// how and when. STRUT:DRIVE:KIND with DRIVE 0..3 (node DRIVE + 1) and KIND one of
//   fault[=CODE]@T         the drive faults at run time T (error code CODE, default 0x2310)
//   heartbeat@T[-T2]       its heartbeat stops at T (and resumes at T2)
//   emcy[=CODE]@T[-T2]     it sends an EMCY at T (default 0x4210) without faulting, and the
//                          error-reset EMCY (0x0000) at T2: the board holds from T to T2
//   sdo-abort=OBJECT       its SDO server aborts every access to OBJECT (e.g. 0x6081)
//   boot-fault[=CODE]      it powers up in fault
#include <string>

#include "sim_hal/hil/drive_buses.hpp"

namespace sb::cli {

// Throws std::runtime_error (one line naming the text) on anything else.
sim::hil::DriveFaultSpec parse_drive_fault_spec(const std::string& text);

}  // namespace sb::cli
