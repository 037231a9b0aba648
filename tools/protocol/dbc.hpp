#pragma once
// A small reader of DBC files: nodes, messages (BO_), signals (SG_, both byte orders, no
// multiplexing), comments (CM_), value names (VAL_) and cycle times (BA_ "GenMsgCycleTime").
// It never looks at kMessages, so checking its result against the table is an independent check
// of the generated file, and decoding a capture with it decodes what other DBC tools would.
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace sb::protocol {

struct DbcSignal {
  std::string name;
  int start_bit = 0;
  int bit_length = 0;
  bool little_endian = true;  // @1 (Intel); @0 is Motorola
  bool is_signed = false;
  double scale = 1.0;
  double offset = 0.0;
  double minimum = 0.0;
  double maximum = 0.0;
  std::string unit;
  std::vector<std::string> receivers;
  std::string comment;
  std::map<std::int64_t, std::string> value_names;
};

struct DbcMessage {
  std::uint32_t id = 0;  // without the extended-frame flag
  bool extended = false;
  std::string name;
  int dlc = 0;
  std::string transmitter;
  std::vector<std::string> extra_transmitters;  // BO_TX_BU_
  std::vector<DbcSignal> signals;
  std::string comment;
  int cycle_time_ms = 0;  // 0: not cyclic / not given

  const DbcSignal* find_signal(std::string_view name) const;
};

struct Dbc {
  std::string version;
  std::vector<std::string> nodes;
  std::vector<DbcMessage> messages;

  const DbcMessage* find(std::uint32_t id, bool extended = false) const;
  const DbcMessage* find(std::string_view name) const;
};

struct DbcParseResult {
  std::optional<Dbc> dbc;  // empty on error
  std::string error;       // "line N: ..." when parsing failed
};

DbcParseResult parse_dbc(std::string_view text);
DbcParseResult load_dbc_file(const std::string& path);

// The raw value of a signal in a payload (sign-extended when signed); false when the signal
// reaches past data.size() bytes.
bool extract_raw(const DbcSignal& s, const std::vector<std::uint8_t>& data, std::int64_t& raw);

}  // namespace sb::protocol
