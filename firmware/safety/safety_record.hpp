#pragma once
// The board's safety record: the e-stop latch as the store keeps it across restarts
// (docs/ARCHITECTURE.md, "E-stop semantics"). Little-endian, 12 bytes:
//
//   offset  size  field
//        0     4  magic "SBES" (0x53454253)
//        4     1  format (1)
//        5     1  latched (0 or 1)
//        6     1  source: who latched it (estop_latch.hpp's source values)
//        7     1  reserved, 0
//        8     4  CRC-32 of bytes 0..7
//
// A record that is missing (on a store that is not blank), damaged or unreadable is lost safety
// state: the board boots latched and says why; only a signed clear, whose write of a new record
// must succeed, releases it.
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "hal/policy_store.hpp"

namespace sb::fw {

inline constexpr std::size_t kSafetyRecordBytes = 12;
static_assert(kSafetyRecordBytes <= hal::kSafetyRecordMaxBytes);

struct EstopRecord {
  bool latched = false;
  std::uint8_t source = 0;
  constexpr bool operator==(const EstopRecord&) const = default;
};

// What the board found in its store at boot.
enum class SafetyState : std::uint8_t {
  kOk,                // a valid record
  kBlank,             // a new store: not latched, the record is written before the board rolls
  kStoreUnavailable,  // the store could not be opened
  kRecordMissing,     // a store with history (or no store at all) and no record
  kRecordDamaged,     // wrong size, magic, format, value or CRC
};

constexpr const char* to_string(SafetyState s) {
  switch (s) {
    case SafetyState::kOk:
      return "ok";
    case SafetyState::kBlank:
      return "blank store";
    case SafetyState::kStoreUnavailable:
      return "store unavailable";
    case SafetyState::kRecordMissing:
      return "safety record missing";
    case SafetyState::kRecordDamaged:
      return "safety record damaged";
  }
  return "?";
}

using SafetyRecordBytes = std::array<std::uint8_t, kSafetyRecordBytes>;

SafetyRecordBytes serialize_safety_record(const EstopRecord& r);
// kOk or kRecordDamaged (kRecordMissing for no bytes at all).
SafetyState parse_safety_record(std::span<const std::uint8_t> bytes, EstopRecord& out);

struct PersistedEstop {
  SafetyState state = SafetyState::kRecordMissing;
  EstopRecord record{};  // meaningful for kOk
};

// The store's record at boot (init() may touch storage).
PersistedEstop read_persisted_estop(const hal::PolicyStore& store);
// Replaces the store's record; false when the store could not keep it.
bool write_persisted_estop(hal::PolicyStore& store, const EstopRecord& r);

}  // namespace sb::fw
