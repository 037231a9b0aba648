#pragma once
// Names of the special raw values of some signals (DBC VAL_, the doc's value column). The signal
// names are checked against kMessages at compile time; the numbers come from the firmware's enums.
#include <cstdint>
#include <vector>

#include "firmware/protocol/message_table.hpp"

namespace sb::protocol {

struct ValueName {
  std::int64_t raw = 0;
  const char* name = "";
};

struct ValueTable {
  fw::proto::MsgId message{};
  int signal = 0;  // index into the message's signals
  std::vector<ValueName> values;
};

std::vector<ValueTable> value_tables();

// The table of (message, signal), or nullptr.
const ValueTable* find_value_table(fw::proto::MsgId message, int signal);

struct FaultBitName {
  std::uint8_t mask = 0;
  const char* name = "";
  bool inhibiting = false;
};

// The bits of the status frame's fault_word, for the doc.
std::vector<FaultBitName> fault_bits();

}  // namespace sb::protocol
