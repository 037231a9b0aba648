#pragma once
// The fault word in every status frame: why this board is not rolling (inhibiting bits) and what
// else is wrong while it rolls (report bits).
#include <cstdint>

namespace sb::fw {

enum FaultBit : std::uint8_t {
  // Inhibiting: while any is set the board holds its muscles' current lengths.
  kFaultEstop = 1u << 0,          // e-stop latched; cleared only by host-control clear_faults
  kFaultUnknownState = 1u << 2,   // no base face, or two or more struts' contacts are unknown
  kFaultNoGoal = 1u << 3,         // no fresh goal, the navigator said stop, or no flop edge
  kFaultDriveFeedback = 1u << 4,  // a drive's feedback is invalid or stale
  kFaultSensorInvalid = 1u << 5,  // one of this board's endcap sensors did not answer
  // Reported, not inhibiting.
  kFaultStaleContacts = 1u << 1,  // another strut's status is older than status_timeout_us: the
                                  //   face comes from the known bits; two or more struts missing
                                  //   also set kFaultUnknownState
  kFaultPoolInvalid = 1u << 6,    // the stored pool was rejected: running the built-in pool
  kFaultBusError = 1u << 7,       // a send or poll failed or the error counters rose; latched
                                  //   until host-control clear_faults
};

inline constexpr std::uint8_t kInhibitingFaults =
    kFaultEstop | kFaultUnknownState | kFaultNoGoal | kFaultDriveFeedback | kFaultSensorInvalid;

constexpr bool may_roll(std::uint8_t fault_word) {
  return (fault_word & kInhibitingFaults) == 0;
}

}  // namespace sb::fw
