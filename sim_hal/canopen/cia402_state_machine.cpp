#include "sim_hal/canopen/cia402_state_machine.hpp"

namespace sb::sim {

namespace c402 = fw::cia402;
using State = c402::State;

Cia402Command decode_controlword(std::uint16_t cw) {
  if ((cw & c402::kCwFaultReset) != 0) return Cia402Command::kNone;
  if ((cw & 0x0082u) == c402::kCmdDisableVoltage) return Cia402Command::kDisableVoltage;
  if ((cw & 0x0086u) == c402::kCmdQuickStop) return Cia402Command::kQuickStop;
  if ((cw & 0x0087u) == c402::kCmdShutdown) return Cia402Command::kShutdown;
  if ((cw & 0x008Fu) == c402::kCmdSwitchOn) return Cia402Command::kSwitchOn;
  if ((cw & 0x008Fu) == c402::kCmdEnableOperation) return Cia402Command::kSwitchOnAndEnable;
  return Cia402Command::kNone;
}

int Cia402StateMachine::go(State next, int transition) {
  state_ = next;
  last_transition_ = transition;
  return transition;
}

void Cia402StateMachine::power_up(bool in_fault) {
  previous_controlword_ = 0;
  go(State::kNotReadyToSwitchOn, 0);
  if (in_fault) {
    go(State::kFaultReactionActive, 13);
  } else {
    go(State::kSwitchOnDisabled, 1);
  }
}

int Cia402StateMachine::on_controlword(std::uint16_t cw) {
  const bool reset_edge =
      (cw & c402::kCwFaultReset) != 0 && (previous_controlword_ & c402::kCwFaultReset) == 0;
  previous_controlword_ = cw;
  const Cia402Command cmd = decode_controlword(cw);
  switch (state_) {
    case State::kSwitchOnDisabled:
      if (cmd == Cia402Command::kShutdown) return go(State::kReadyToSwitchOn, 2);
      break;
    case State::kReadyToSwitchOn:
      if (cmd == Cia402Command::kSwitchOn) return go(State::kSwitchedOn, 3);
      if (cmd == Cia402Command::kSwitchOnAndEnable) {
        go(State::kSwitchedOn, 3);
        return go(State::kOperationEnabled, 4);
      }
      if (cmd == Cia402Command::kDisableVoltage || cmd == Cia402Command::kQuickStop) {
        return go(State::kSwitchOnDisabled, 7);
      }
      break;
    case State::kSwitchedOn:
      if (cmd == Cia402Command::kSwitchOnAndEnable) return go(State::kOperationEnabled, 4);
      if (cmd == Cia402Command::kShutdown) return go(State::kReadyToSwitchOn, 6);
      if (cmd == Cia402Command::kDisableVoltage || cmd == Cia402Command::kQuickStop) {
        return go(State::kSwitchOnDisabled, 10);
      }
      break;
    case State::kOperationEnabled:
      if (cmd == Cia402Command::kSwitchOn) return go(State::kSwitchedOn, 5);
      if (cmd == Cia402Command::kShutdown) return go(State::kReadyToSwitchOn, 8);
      if (cmd == Cia402Command::kDisableVoltage) return go(State::kSwitchOnDisabled, 9);
      if (cmd == Cia402Command::kQuickStop) return go(State::kQuickStopActive, 11);
      break;
    case State::kQuickStopActive:
      if (cmd == Cia402Command::kDisableVoltage) return go(State::kSwitchOnDisabled, 12);
      if (cmd == Cia402Command::kSwitchOnAndEnable && quick_stop_stays_) {
        return go(State::kOperationEnabled, 16);
      }
      break;
    case State::kFault:
      if (reset_edge && !fault_persistent_) return go(State::kSwitchOnDisabled, 15);
      break;
    case State::kNotReadyToSwitchOn:
    case State::kFaultReactionActive:
    case State::kUnknown:
      break;
  }
  return -1;
}

bool Cia402StateMachine::fault() {
  if (state_ == State::kFault || state_ == State::kFaultReactionActive) return false;
  go(State::kFaultReactionActive, 13);
  return true;
}

void Cia402StateMachine::fault_reaction_done() {
  if (state_ == State::kFaultReactionActive) go(State::kFault, 14);
}

void Cia402StateMachine::quick_stop_done() {
  if (state_ == State::kQuickStopActive && !quick_stop_stays_) go(State::kSwitchOnDisabled, 12);
}

}  // namespace sb::sim
