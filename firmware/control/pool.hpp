#pragma once
// A policy pool: for each canonical state (closed ABC,AB and open DEF,DE) the target rest length
// of each of the 24 roles. Pools live in hal::PolicyStore slots in a fixed little-endian record:
//
//   offset  size  field
//        0     4  magic "SBPL" (0x4C504253)
//        4     2  format version (1)
//        6     2  target count (48)
//        8     4  pool version
//       12    96  48 x u16 target rest length, 0.1 mm, kind-major: [closed roles 0..23, open 0..23]
//      108     4  record CRC-32 of bytes 0..107
//
// Two CRCs, two jobs: the record CRC protects everything in the slot (a single flipped bit anywhere
// is rejected); Pool::crc32, the CRC-32 of the 96 target bytes alone, names the pool's content
// (its low byte is in every status frame, so boards running different pools are visible).
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "firmware/config.hpp"
#include "firmware/pooling/flop_states.hpp"
#include "firmware/topology/geometry.hpp"

namespace sb::fw {

using PoolTargets = std::array<std::array<float, topo::kCables>, pool::kCanonicalStates>;

struct Pool {
  std::uint32_t version = 0;
  std::uint32_t crc32 = 0;  // of the 96 serialised target bytes; see pool_targets_crc32
  PoolTargets targets_m{};  // [kind][role]
};

inline constexpr std::uint32_t kPoolMagic = 0x4C504253u;  // "SBPL" read little-endian
inline constexpr std::uint16_t kPoolFormatVersion = 1;
inline constexpr int kPoolTargetCount = pool::kCanonicalStates * topo::kCables;
inline constexpr std::size_t kPoolTargetBytes = 2 * static_cast<std::size_t>(kPoolTargetCount);
inline constexpr std::size_t kPoolTargetsOffset = 12;
inline constexpr std::size_t kPoolCrcOffset = kPoolTargetsOffset + kPoolTargetBytes;
inline constexpr std::size_t kPoolRecordBytes = kPoolCrcOffset + 4;
inline constexpr double kPoolLengthUnit_m = 0.0001;

enum class PoolError : std::uint8_t {
  kOk = 0,
  kNoActiveSlot,  // the store has no active pool (normal on a fresh board)
  kEmpty,         // the active slot holds nothing, or reading it failed
  kTruncated,     // shorter than a record
  kBadMagic,
  kBadFormat,   // unknown format version or target count
  kBadCrc,      // the record CRC does not match
  kOutOfRange,  // a target outside the firmware's rest-length limits
};

const char* to_string(PoolError e);

// A length in the record's 0.1 mm unit, rounded and saturated to u16.
std::uint16_t encode_pool_length(float length_m);
float decode_pool_length(std::uint16_t units);

std::uint32_t pool_targets_crc32(const PoolTargets& targets_m);

// The pool with targets quantised to the record's resolution and its CRC filled in, so that
// serialise/parse round-trips it exactly.
Pool make_pool(std::uint32_t version, const PoolTargets& targets_m);

// Writes the record; returns its size, or 0 when out is too small.
std::size_t serialize_pool(const Pool& pool, std::span<std::uint8_t> out);

// Parses and validates a record; `out` is written only when the result is kOk.
PoolError parse_pool(std::span<const std::uint8_t> bytes, const RestLengthLimits& limits,
                     Pool& out);

}  // namespace sb::fw
