#pragma once
// A CiA 301 object dictionary: typed entries with access rights and PDO mappability, read and
// written by the SDO server (with the spec's abort codes) and by the drive itself. The drive's
// own rules (a mode it does not offer, min > max, ...) are per-entry checks run before a store.
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "firmware/drives/cia402/canopen.hpp"

namespace sb::sim {

enum class OdAccess : std::uint8_t { kConst, kReadOnly, kWriteOnly, kReadWrite };
// Which PDO may map an entry: a receive PDO writes it, a transmit PDO reads it.
enum class OdPdo : std::uint8_t { kNone, kRx, kTx };

// nullopt = the access succeeded.
using SdoResult = std::optional<fw::canopen::SdoAbort>;

struct OdEntry {
  std::uint16_t index = 0;
  std::uint8_t sub = 0;
  std::uint8_t size_bytes = 4;  // 1, 2 or 4; 0 = VISIBLE_STRING (in text)
  bool is_signed = false;
  OdAccess access = OdAccess::kReadWrite;
  OdPdo pdo = OdPdo::kNone;
  std::uint32_t value = 0;  // as stored on the wire (two's complement for signed)
  std::string text{};
  // Run on a write before the store: the drive's value rules.
  std::function<SdoResult(std::uint32_t)> check{};
  // Run after the store: what writing the object does (a controlword drives the state machine).
  std::function<void(std::uint32_t)> on_write{};
};

class ObjectDictionary {
 public:
  void add(OdEntry entry);

  const OdEntry* find(std::uint16_t index, std::uint8_t sub) const;
  bool has_index(std::uint16_t index) const;

  // Access from the bus (SDO): existence, sub-index, access right, length, then the entry's check.
  SdoResult read(std::uint16_t index, std::uint8_t sub, std::vector<std::uint8_t>& bytes) const;
  SdoResult write(std::uint16_t index, std::uint8_t sub, std::span<const std::uint8_t> bytes);
  // Access from a receive PDO: the mapping was checked when it was configured, so no access
  // right check; the value rules still apply.
  SdoResult write_from_pdo(std::uint16_t index, std::uint8_t sub, std::uint32_t value);

  // The device's own access (its measured values, its state): no rules, no on_write.
  std::uint32_t get(std::uint16_t index, std::uint8_t sub) const;
  std::int32_t get_signed(std::uint16_t index, std::uint8_t sub) const;  // sign-extended
  void set(std::uint16_t index, std::uint8_t sub, std::uint32_t value);

  // Every entry with first_index <= index <= last_index back to the value it was added with
  // (NMT reset node: all; reset communication: 0x1000..0x1FFF).
  void reset_to_defaults(std::uint16_t first_index, std::uint16_t last_index);

 private:
  static std::uint32_t key(std::uint16_t index, std::uint8_t sub) {
    return static_cast<std::uint32_t>(index) << 8 | sub;
  }
  SdoResult locate(std::uint16_t index, std::uint8_t sub, const OdEntry*& entry) const;
  SdoResult store(OdEntry& entry, std::uint32_t value);

  std::map<std::uint32_t, OdEntry> entries_;
  std::map<std::uint32_t, std::uint32_t> defaults_;
};

}  // namespace sb::sim
