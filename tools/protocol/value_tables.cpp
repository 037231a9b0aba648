#include "tools/protocol/value_tables.hpp"

#include "firmware/command/command_codes.hpp"
#include "firmware/control/recovery_kind.hpp"
#include "firmware/protocol/messages.hpp"
#include "firmware/safety/fault_word.hpp"
#include "firmware/upload/upload_codes.hpp"

namespace sb::protocol {
namespace {

using fw::proto::MsgId;
using fw::proto::NodeState;
using fw::proto::signal_index;
using fw::proto::SlotRole;

constexpr std::int64_t raw(NodeState s) {
  return static_cast<std::int64_t>(s);
}
constexpr std::int64_t raw(fw::proto::SlotRole r) {
  return static_cast<std::int64_t>(r);
}

ValueTable recovery_kinds() {
  ValueTable t{MsgId::kStrutStatus, signal_index(MsgId::kStrutStatus, "recovery"), {}};
  for (int k = 0; k < fw::kRecoveryKinds; ++k) {
    // recovery_name returns views of string literals, so data() is NUL-terminated.
    t.values.push_back({k, fw::recovery_name(static_cast<fw::RecoveryKind>(k)).data()});
  }
  return t;
}

ValueTable abort_reasons(MsgId message, int signal) {
  ValueTable t{message, signal, {}};
  for (int r = 0; r < fw::upload::kAbortReasons; ++r) {
    t.values.push_back({r, fw::upload::to_string(static_cast<fw::upload::AbortReason>(r))});
  }
  return t;
}

ValueTable ack_kinds() {
  ValueTable t{MsgId::kUploadAck, signal_index(MsgId::kUploadAck, "kind"), {}};
  for (const auto k :
       {fw::upload::AckKind::kBegun, fw::upload::AckKind::kBlock, fw::upload::AckKind::kStored}) {
    t.values.push_back({static_cast<std::int64_t>(k), fw::upload::to_string(k)});
  }
  return t;
}

ValueTable command_codes(MsgId message, int signal) {
  ValueTable t{message, signal, {}};
  for (int c = 0; c < fw::command::kCommandCount; ++c) {
    t.values.push_back({c, fw::command::to_string(static_cast<fw::command::Command>(c))});
  }
  return t;
}

ValueTable command_results() {
  ValueTable t{MsgId::kCommandReply, signal_index(MsgId::kCommandReply, "result"), {}};
  for (int r = 0; r < fw::command::kResultCount; ++r) {
    t.values.push_back({r, fw::command::to_string(static_cast<fw::command::Result>(r))});
  }
  return t;
}

}  // namespace

std::vector<ValueTable> value_tables() {
  return {
      recovery_kinds(),
      ack_kinds(),
      {MsgId::kPoolSlot,
       signal_index(MsgId::kPoolSlot, "role"),
       {{raw(SlotRole::kInactive), "inactive"},
        {raw(SlotRole::kActive), "active"},
        {raw(SlotRole::kPrevious), "previous"}}},
      {MsgId::kPoolSlotOrigin,
       signal_index(MsgId::kPoolSlotOrigin, "signer"),
       {{0, "none"}, {1, "robot_key"}, {2, "rotated_key"}, {3, "other"}}},
      abort_reasons(MsgId::kUploadAbort, signal_index(MsgId::kUploadAbort, "reason")),
      abort_reasons(MsgId::kUploadCancel, signal_index(MsgId::kUploadCancel, "reason")),
      {MsgId::kStrutStatus,
       signal_index(MsgId::kStrutStatus, "face"),
       {{fw::proto::kUnknown8, "unknown"}}},
      {MsgId::kStrutStatus,
       signal_index(MsgId::kStrutStatus, "flop_state"),
       {{fw::proto::kUnknown8, "none"}}},
      {MsgId::kHeartbeat,
       signal_index(MsgId::kHeartbeat, "state"),
       {{raw(NodeState::kBooting), "booting"},
        {raw(NodeState::kRunning), "running"},
        {raw(NodeState::kHolding), "holding"},
        {raw(NodeState::kEstopped), "estopped"},
        {raw(NodeState::kFault), "fault"},
        {raw(NodeState::kDuplicateId), "duplicate_id"}}},
      command_codes(MsgId::kCommandBegin, signal_index(MsgId::kCommandBegin, "command")),
      command_codes(MsgId::kCommandReply, signal_index(MsgId::kCommandReply, "command")),
      command_results(),
  };
}

const ValueTable* find_value_table(MsgId message, int signal) {
  static const std::vector<ValueTable> tables = value_tables();
  for (const ValueTable& t : tables) {
    if (t.message == message && t.signal == signal) return &t;
  }
  return nullptr;
}

std::vector<FaultBitName> fault_bits() {
  using namespace sb::fw;
  const auto inhibits = [](std::uint8_t m) { return (kInhibitingFaults & m) != 0; };
  const std::vector<std::pair<std::uint8_t, const char*>> bits{
      {kFaultEstop, "e-stop latched"},
      {kFaultStaleContacts, "another strut's contact bits are stale"},
      {kFaultUnknownState, "no base face"},
      {kFaultNoGoal, "no fresh goal, navigator said stop, or no flop edge"},
      {kFaultDriveFeedback, "a drive's feedback is invalid or stale"},
      {kFaultSensorInvalid, "one of the board's endcap sensors did not answer"},
      {kFaultPoolInvalid, "stored pool rejected: running the built-in pool"},
      {kFaultBusError, "a send or poll failed or the error counters rose"},
  };
  std::vector<FaultBitName> out;
  out.reserve(bits.size());
  for (const auto& [mask, name] : bits) out.push_back({mask, name, inhibits(mask)});
  return out;
}

}  // namespace sb::protocol
