#pragma once
// A policy pool: for each canonical state (closed ABC,AB and open DEF,DE) the target rest length
// of each of the 24 roles. Pools live in hal::PolicyStore slots in a fixed little-endian record:
//
//   offset  size  field
//        0     4  magic "SBPL" (0x4C504253)
//        4     2  format version (2)
//        6     2  target count (48)
//        8     4  pool version
//       12    96  48 x u16 target rest length, 0.1 mm, kind-major: [closed roles 0..23, open 0..23]
//      108    16  provenance: origin kind, ASCII, NUL-padded ("evolved", "hand-written")
//      124    32  provenance: SHA-256 of the pool file's description and origin (host-computed)
//      156     8  signer key id: the first 8 bytes of the signing Ed25519 public key
//      164    64  Ed25519 signature of bytes 0..163
//      228     4  record CRC-32 of bytes 0..227
//
// The signature covers everything that says what the board will do and where it came from; the
// record CRC is the cheap transport check before it. Format 1 (no provenance, no signature) is
// refused as unsigned. Three checksums, three jobs: the record CRC protects everything in the slot
// (a single flipped bit anywhere is rejected); the signature says who made it; Pool::crc32, the
// CRC-32 of the 96 target bytes alone, names the pool's content (its low byte is in every status
// frame, so boards running different pools are visible).
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "firmware/config.hpp"
#include "firmware/pooling/flop_states.hpp"
#include "firmware/topology/geometry.hpp"
#include "hal/signature_verifier.hpp"

namespace sb::fw {

using PoolTargets = std::array<std::array<float, topo::kCables>, pool::kCanonicalStates>;

struct Pool {
  std::uint32_t version = 0;
  std::uint32_t crc32 = 0;  // of the 96 serialised target bytes; see pool_targets_crc32
  PoolTargets targets_m{};  // [kind][role]
};

inline constexpr std::uint32_t kPoolMagic = 0x4C504253u;  // "SBPL" read little-endian
inline constexpr std::uint16_t kPoolFormatVersion = 2;
inline constexpr std::uint16_t kPoolUnsignedFormatVersion = 1;
inline constexpr int kPoolTargetCount = pool::kCanonicalStates * topo::kCables;
inline constexpr std::size_t kPoolTargetBytes = 2 * static_cast<std::size_t>(kPoolTargetCount);
inline constexpr std::size_t kPoolTargetsOffset = 12;
inline constexpr std::size_t kPoolOriginKindBytes = 16;
inline constexpr std::size_t kPoolOriginKindOffset = kPoolTargetsOffset + kPoolTargetBytes;
inline constexpr std::size_t kPoolDigestBytes = 32;
inline constexpr std::size_t kPoolDigestOffset = kPoolOriginKindOffset + kPoolOriginKindBytes;
inline constexpr std::size_t kKeyIdBytes = 8;
inline constexpr std::size_t kPoolKeyIdOffset = kPoolDigestOffset + kPoolDigestBytes;
inline constexpr std::size_t kPoolSignatureOffset = kPoolKeyIdOffset + kKeyIdBytes;
inline constexpr std::size_t kPoolSignedBytes = kPoolSignatureOffset;  // bytes 0..163
inline constexpr std::size_t kPoolCrcOffset = kPoolSignatureOffset + hal::kSignatureBytes;
inline constexpr std::size_t kPoolRecordBytes = kPoolCrcOffset + 4;
inline constexpr double kPoolLengthUnit_m = 0.0001;

using KeyId = std::array<std::uint8_t, kKeyIdBytes>;

// Where a pool came from, as far as the board carries it (the full story is in the pool file,
// which the digest pins down).
struct PoolProvenance {
  std::array<char, kPoolOriginKindBytes> origin_kind{};  // NUL-padded, not necessarily terminated
  std::array<std::uint8_t, kPoolDigestBytes> digest{};
};

struct PoolSignatureBlock {
  KeyId key_id{};            // all zero: unsigned
  hal::Signature ed25519{};  // of the record's bytes 0..163
};

// Everything a record holds.
struct PoolRecord {
  Pool pool;
  PoolProvenance provenance;
  PoolSignatureBlock signature;
};

enum class PoolError : std::uint8_t {
  kOk = 0,
  kNoActiveSlot,  // the store has no active pool (normal on a fresh board)
  kEmpty,         // the active slot holds nothing, or reading it failed
  kTruncated,     // shorter or longer than a record
  kBadMagic,
  kBadFormat,         // unknown format version, target count or malformed provenance
  kBadCrc,            // the record CRC does not match
  kOutOfRange,        // a target outside the firmware's rest-length limits
  kUnsigned,          // no signature (all-zero signer, or a format-1 record)
  kUnknownSigner,     // signed by a key this board does not trust
  kBadSignature,      // the signature does not verify under the signer's key
  kStoreUnavailable,  // the store could not be opened (read-only, unreadable, missing)
  kActiveSlot,        // a write into the active slot: only the inactive one is written
  kStoreFailed,       // the store refused or failed the write
  kStaleKey,          // a key record whose serial is not above the one the board holds
  kOrderDamaged,      // the store's activation order is damaged: nothing is taken as active
};

const char* to_string(PoolError e);

// A length in the record's 0.1 mm unit, rounded and saturated to u16.
std::uint16_t encode_pool_length(float length_m);
float decode_pool_length(std::uint16_t units);

std::uint32_t pool_targets_crc32(const PoolTargets& targets_m);

// The pool with targets quantised to the record's resolution and its CRC filled in, so that
// serialise/parse round-trips it exactly.
Pool make_pool(std::uint32_t version, const PoolTargets& targets_m);

// Writes the record; returns its size, or 0 when out is too small. The Pool overload writes an
// unsigned record with empty provenance (what the board does to check its built-in pool).
std::size_t serialize_pool(const PoolRecord& record, std::span<std::uint8_t> out);
std::size_t serialize_pool(const Pool& pool, std::span<std::uint8_t> out);

// Parses and validates a record: size, magic, format, count, provenance, CRC and ranges. It does
// not check the signature (see pool_trust.hpp), only that one is present: an unsigned record is
// kUnsigned (its content is otherwise good). `out` is written only on kOk or kUnsigned.
PoolError parse_pool_record(std::span<const std::uint8_t> bytes, const RestLengthLimits& limits,
                            PoolRecord& out);
// The same; kUnsigned counts as a valid parse here (for callers that judge trust themselves).
PoolError parse_pool(std::span<const std::uint8_t> bytes, const RestLengthLimits& limits,
                     Pool& out);

}  // namespace sb::fw
