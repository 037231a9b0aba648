#pragma once
// The CiA 402 power drive state machine (CiA 402-2 figure 23): its states, transitions 0..16 and
// the controlword commands of table 33. The drive around it decides when a quick stop or a fault
// reaction has finished (transitions 12 and 14); this class only keeps the table.
#include <cstdint>

#include "firmware/drives/cia402/cia402_profile.hpp"

namespace sb::sim {

class Cia402StateMachine {
 public:
  using State = fw::cia402::State;

  // Transitions 0 and 1 (power on, self-test passed), or 0 then 13 (a drive that powers up in
  // fault; the fault reaction then finishes as any other).
  void power_up(bool in_fault);

  // A controlword taking effect (an SDO write, or an RPDO actuated at SYNC). Returns the number
  // of the last transition taken, or -1 for none. Fault reset acts on the rising edge of bit 7.
  int on_controlword(std::uint16_t controlword);

  // Transition 13: a fault from any state but the fault states themselves. False if ignored.
  bool fault();
  // Transition 14: the fault reaction has finished.
  void fault_reaction_done();
  // Transition 12 by completion: the quick stop ramp reached standstill and the option code
  // (1..4) says to switch on disabled.
  void quick_stop_done();

  // Option codes 5..8 stay in quick stop active, and only they allow transition 16.
  void set_quick_stop_stays(bool stays) { quick_stop_stays_ = stays; }
  // A fault reset that cannot clear the fault (it is still present): transition 15 refused.
  void set_fault_persistent(bool persistent) { fault_persistent_ = persistent; }

  State state() const { return state_; }
  int last_transition() const { return last_transition_; }

 private:
  int go(State next, int transition);

  State state_ = State::kNotReadyToSwitchOn;
  int last_transition_ = -1;
  std::uint16_t previous_controlword_ = 0;
  bool quick_stop_stays_ = false;
  bool fault_persistent_ = false;
};

// Table 33: a controlword's command, from bits 7, 3, 2, 1, 0 (x = don't care).
enum class Cia402Command : std::uint8_t {
  kNone,
  kShutdown,           // 0 x 1 1 0
  kSwitchOn,           // 0 0 1 1 1
  kSwitchOnAndEnable,  // 0 1 1 1 1  (= enable operation)
  kDisableVoltage,     // 0 x x 0 x
  kQuickStop,          // 0 x 0 1 x
};
Cia402Command decode_controlword(std::uint16_t controlword);

}  // namespace sb::sim
