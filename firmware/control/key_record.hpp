#pragma once
// The key-rotation record: the robot's second public key, signed by the compiled-in robot key,
// kept in the policy store's key record. Little-endian, like the pool record:
//
//   offset  size  field
//        0     4  magic "SBKR" (0x524B4253)
//        4     2  format version (1)
//        6     2  reserved, 0
//        8     4  serial, >= 1: a board keeps a record only over one with a lower serial
//       12    32  the new Ed25519 public key
//       44     8  signer key id (the first 8 bytes of the signing public key)
//       52    64  Ed25519 signature of bytes 0..51
//      116     4  record CRC-32 of bytes 0..115
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "firmware/control/pool.hpp"
#include "hal/signature_verifier.hpp"

namespace sb::fw {

inline constexpr std::uint32_t kKeyRecordMagic = 0x524B4253u;  // "SBKR" read little-endian
inline constexpr std::uint16_t kKeyRecordFormatVersion = 1;
inline constexpr std::size_t kKeyRecordSerialOffset = 8;
inline constexpr std::size_t kKeyRecordKeyOffset = 12;
inline constexpr std::size_t kKeyRecordSignerOffset = kKeyRecordKeyOffset + hal::kPublicKeyBytes;
inline constexpr std::size_t kKeyRecordSignatureOffset = kKeyRecordSignerOffset + kKeyIdBytes;
inline constexpr std::size_t kKeyRecordSignedBytes = kKeyRecordSignatureOffset;  // bytes 0..51
inline constexpr std::size_t kKeyRecordCrcOffset = kKeyRecordSignatureOffset + hal::kSignatureBytes;
inline constexpr std::size_t kKeyRecordBytes = kKeyRecordCrcOffset + 4;

struct KeyRecord {
  std::uint32_t serial = 0;
  hal::PublicKey key{};
  KeyId signer{};
  hal::Signature signature{};
};

// The first kKeyIdBytes of the key: names a key in records and logs without any hashing on board.
KeyId key_id_of(const hal::PublicKey& key);

std::size_t serialize_key_record(const KeyRecord& record, std::span<std::uint8_t> out);

// Size, magic, format, reserved field, serial >= 1, CRC; an all-zero signer is kUnsigned. The
// signature is checked by pool_trust. `out` is written only on kOk.
PoolError parse_key_record(std::span<const std::uint8_t> bytes, KeyRecord& out);

}  // namespace sb::fw
