#include "firmware/control/key_record.hpp"

#include "hal/crc32.hpp"

namespace sb::fw {
namespace {

std::uint32_t get_le(std::span<const std::uint8_t> in, std::size_t at, std::size_t n) {
  std::uint32_t v = 0;
  for (std::size_t i = 0; i < n; ++i) v |= static_cast<std::uint32_t>(in[at + i]) << (8 * i);
  return v;
}
void put_le(std::span<std::uint8_t> out, std::size_t at, std::size_t n, std::uint32_t v) {
  for (std::size_t i = 0; i < n; ++i) out[at + i] = static_cast<std::uint8_t>(v >> (8 * i));
}

}  // namespace

KeyId key_id_of(const hal::PublicKey& key) {
  KeyId id{};
  for (std::size_t i = 0; i < id.size(); ++i) id[i] = key[i];
  return id;
}

std::size_t serialize_key_record(const KeyRecord& record, std::span<std::uint8_t> out) {
  if (out.size() < kKeyRecordBytes) return 0;
  put_le(out, 0, 4, kKeyRecordMagic);
  put_le(out, 4, 2, kKeyRecordFormatVersion);
  put_le(out, 6, 2, 0);
  put_le(out, kKeyRecordSerialOffset, 4, record.serial);
  for (std::size_t i = 0; i < record.key.size(); ++i) out[kKeyRecordKeyOffset + i] = record.key[i];
  for (std::size_t i = 0; i < record.signer.size(); ++i) {
    out[kKeyRecordSignerOffset + i] = record.signer[i];
  }
  for (std::size_t i = 0; i < record.signature.size(); ++i) {
    out[kKeyRecordSignatureOffset + i] = record.signature[i];
  }
  put_le(out, kKeyRecordCrcOffset, 4, crc32(out.first(kKeyRecordCrcOffset)));
  return kKeyRecordBytes;
}

PoolError parse_key_record(std::span<const std::uint8_t> bytes, KeyRecord& out) {
  if (bytes.empty()) return PoolError::kEmpty;
  if (bytes.size() < kKeyRecordBytes) return PoolError::kTruncated;
  if (get_le(bytes, 0, 4) != kKeyRecordMagic) return PoolError::kBadMagic;
  if (bytes.size() != kKeyRecordBytes || get_le(bytes, 4, 2) != kKeyRecordFormatVersion ||
      get_le(bytes, 6, 2) != 0) {
    return PoolError::kBadFormat;
  }
  if (get_le(bytes, kKeyRecordCrcOffset, 4) != crc32(bytes.first(kKeyRecordCrcOffset))) {
    return PoolError::kBadCrc;
  }
  KeyRecord r;
  r.serial = get_le(bytes, kKeyRecordSerialOffset, 4);
  if (r.serial == 0) return PoolError::kBadFormat;
  for (std::size_t i = 0; i < r.key.size(); ++i) r.key[i] = bytes[kKeyRecordKeyOffset + i];
  bool signer_zero = true;
  for (std::size_t i = 0; i < r.signer.size(); ++i) {
    r.signer[i] = bytes[kKeyRecordSignerOffset + i];
    signer_zero = signer_zero && r.signer[i] == 0;
  }
  for (std::size_t i = 0; i < r.signature.size(); ++i) {
    r.signature[i] = bytes[kKeyRecordSignatureOffset + i];
  }
  if (signer_zero) return PoolError::kUnsigned;
  out = r;
  return PoolError::kOk;
}

}  // namespace sb::fw
