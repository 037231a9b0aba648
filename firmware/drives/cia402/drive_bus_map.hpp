#pragma once
// The drive bus's process data as the board configures it on every drive at bring-up: one RPDO
// (controlword, target position) and one TPDO (statusword, position actual, current actual), both
// synchronous, every SYNC. The master writes this mapping by SDO; superball-protocol-gen writes
// the drive bus's DBC and its section of docs/protocol.md from it.
#include <array>
#include <cstdint>

#include "firmware/drives/cia402/canopen.hpp"
#include "firmware/drives/cia402/cia402_profile.hpp"

namespace sb::fw::cia402 {

struct PdoEntry {
  std::uint16_t index;
  std::uint8_t sub;
  std::uint8_t bits;
  bool is_signed;
  const char* name;  // signal name in the DBC
};

inline constexpr std::array<PdoEntry, 2> kRpdo1Map{{
    {kObjControlword, 0, 16, false, "controlword"},
    {kObjTargetPosition, 0, 32, true, "target_position"},
}};
inline constexpr std::array<PdoEntry, 3> kTpdo1Map{{
    {kObjStatusword, 0, 16, false, "statusword"},
    {kObjPositionActual, 0, 32, true, "position_actual"},
    {kObjCurrentActual, 0, 16, true, "current_actual"},
}};

template <std::size_t N>
constexpr int pdo_bits(const std::array<PdoEntry, N>& map) {
  int bits = 0;
  for (const PdoEntry& e : map) bits += e.bits;
  return bits;
}
static_assert(pdo_bits(kRpdo1Map) <= 64 && pdo_bits(kTpdo1Map) <= 64, "a PDO is one CAN frame");

// The board's own node id on its drive bus: its heartbeat is 0x700 + this, and each drive's
// 0x1016:1 names it. Any id but the drives' 1..4; the top of the range keeps it clear of drives
// added later.
inline constexpr std::uint8_t kMasterNodeId = 127;

// A strut's drive k (0..3, the order of topo::kStrutMuscles) is CANopen node k + 1.
inline constexpr int kDrivesPerBus = 4;
constexpr std::uint8_t drive_node_id(int k) {
  return static_cast<std::uint8_t>(k + 1);
}
static_assert(kMasterNodeId > drive_node_id(kDrivesPerBus - 1) && kMasterNodeId <= 127,
              "the board's node id is none of its drives'");

}  // namespace sb::fw::cia402
