#pragma once
// Decodes `candump -L` log lines ("(1700000000.123456) vcan0 081#0102030405060708") into named
// signal values through a DBC file -- the file, not the C++ table, so decoding a capture checks
// what every other DBC tool on the bus would see.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "tools/protocol/dbc.hpp"

namespace sb::protocol {

struct CandumpFrame {
  std::string timestamp;  // as logged, e.g. "1700000000.123456"
  std::string interface;
  std::uint32_t id = 0;
  bool extended = false;  // 8 hex digits of id
  bool remote = false;    // "#R": a remote request, no data
  bool fd = false;        // "##": a CAN FD frame
  std::vector<std::uint8_t> data;
};

struct CandumpParseResult {
  std::optional<CandumpFrame> frame;  // empty on error
  std::string error;
};

CandumpParseResult parse_candump_line(std::string_view line);

// A candump -L line for a classic frame: the inverse of parse_candump_line.
std::string format_candump_line(const std::string& timestamp, const std::string& interface,
                                std::uint32_t id, const std::vector<std::uint8_t>& data);

struct DecodedSignal {
  std::string name;
  std::int64_t raw = 0;
  double value = 0.0;  // raw * scale + offset
  std::string unit;
  std::string value_name;  // from VAL_, empty when the raw value has none
};

struct DecodedFrame {
  CandumpFrame frame;
  const DbcMessage* message = nullptr;  // nullptr: the id is not in the DBC
  std::vector<DecodedSignal> signals;
  std::string problem;  // why the frame could not be decoded fully ("short frame", ...), or empty

  const DecodedSignal* find(std::string_view name) const;
};

class CandumpDecoder {
 public:
  explicit CandumpDecoder(Dbc dbc) : dbc_(std::move(dbc)) {}

  DecodedFrame decode(const CandumpFrame& frame) const;
  // One log line; the error of a line that is not a candump -L frame is in problem, frame empty.
  DecodedFrame decode_line(std::string_view line) const;

  const Dbc& dbc() const { return dbc_; }

 private:
  Dbc dbc_;
};

// One line of text: "(ts) iface ID NAME sig=value unit ...".
std::string format_decoded(const DecodedFrame& f);

}  // namespace sb::protocol
