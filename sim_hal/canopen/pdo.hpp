#pragma once
// CiA 301 PDOs over an object dictionary: the communication (0x14xx / 0x18xx) and mapping
// (0x16xx / 0x1Axx) objects with the spec's configuration rules, and the packing of a PDO's
// bytes through the mapping as configured.
#include <cstdint>
#include <span>
#include <vector>

#include "hal/can_frame.hpp"
#include "sim_hal/canopen/object_dictionary.hpp"

namespace sb::sim {

struct PdoMapped {
  std::uint16_t index;
  std::uint8_t sub;
  std::uint8_t bits;
};

struct PdoObjects {
  std::uint16_t comm_index;     // 0x1400 + n or 0x1800 + n
  std::uint16_t mapping_index;  // 0x1600 + n or 0x1A00 + n
  OdPdo direction;              // kRx: an RPDO (maps writable objects), kTx: a TPDO
};

inline constexpr int kPdoMaxEntries = 8;
inline constexpr int kPdoMaxBits = 64;

// Adds the PDO's communication and mapping entries, with their rules:
// - COB-ID (sub 1): bit 29 (extended id) refused; while the PDO is valid (bit 31 clear) only
//   bit 31 may change, else 0x0609 0030;
// - transmission type (sub 2): only 1 (every SYNC) is offered, else 0x0609 0030;
// - mapping entries (sub 1..8) and their count (sub 0) writable only while the PDO is not valid
//   (0x0601 0000 otherwise); an entry must name an object this direction may map with the
//   object's own length (0x0604 0041), an entry may be written only while sub 0 = 0
//   (0x0601 0000), and sub 0 = N only if entries 1..N map at most 64 bits (0x0604 0042).
// The dictionary must outlive the checks (they refer to it).
void add_pdo_objects(ObjectDictionary& od, const PdoObjects& pdo, std::uint32_t default_cob_id,
                     std::span<const PdoMapped> default_mapping);

bool pdo_valid(const ObjectDictionary& od, const PdoObjects& pdo);
std::uint16_t pdo_cob_id(const ObjectDictionary& od, const PdoObjects& pdo);
std::vector<PdoMapped> pdo_mapping(const ObjectDictionary& od, const PdoObjects& pdo);
int pdo_length_bytes(const std::vector<PdoMapped>& mapping);

// A TPDO's frame: each mapped object's value, little-endian, in mapping order.
hal::CanFrame pack_tpdo(const ObjectDictionary& od, const PdoObjects& pdo);
// An RPDO's bytes into its mapped objects (each write runs the object's rules and effect).
// False if the frame is shorter than the mapping (the caller reports a PDO length error).
bool unpack_rpdo(ObjectDictionary& od, const PdoObjects& pdo, std::span<const std::uint8_t> data);

}  // namespace sb::sim
