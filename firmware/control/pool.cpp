#include "firmware/control/pool.hpp"

#include <cmath>

#include "hal/crc32.hpp"

namespace sb::fw {
namespace {

void put_u16(std::span<std::uint8_t> out, std::size_t at, std::uint16_t v) {
  out[at] = static_cast<std::uint8_t>(v & 0xFFu);
  out[at + 1] = static_cast<std::uint8_t>(v >> 8);
}
void put_u32(std::span<std::uint8_t> out, std::size_t at, std::uint32_t v) {
  for (std::size_t i = 0; i < 4; ++i) out[at + i] = static_cast<std::uint8_t>(v >> (8 * i));
}
std::uint16_t get_u16(std::span<const std::uint8_t> in, std::size_t at) {
  return static_cast<std::uint16_t>(in[at] | (in[at + 1] << 8));
}
std::uint32_t get_u32(std::span<const std::uint8_t> in, std::size_t at) {
  std::uint32_t v = 0;
  for (std::size_t i = 0; i < 4; ++i) v |= static_cast<std::uint32_t>(in[at + i]) << (8 * i);
  return v;
}

template <std::size_t N>
void copy_into(std::span<std::uint8_t> out, std::size_t at, const std::array<std::uint8_t, N>& v) {
  for (std::size_t i = 0; i < N; ++i) out[at + i] = v[i];
}
template <std::size_t N>
void copy_from(std::span<const std::uint8_t> in, std::size_t at, std::array<std::uint8_t, N>& v) {
  for (std::size_t i = 0; i < N; ++i) v[i] = in[at + i];
}

std::array<std::uint8_t, kPoolTargetBytes> target_bytes(const PoolTargets& targets_m) {
  std::array<std::uint8_t, kPoolTargetBytes> bytes{};
  std::size_t at = 0;
  for (const auto& kind : targets_m) {
    for (const float t : kind) {
      put_u16(bytes, at, encode_pool_length(t));
      at += 2;
    }
  }
  return bytes;
}

}  // namespace

const char* to_string(PoolError e) {
  switch (e) {
    case PoolError::kOk:
      return "ok";
    case PoolError::kNoActiveSlot:
      return "no active slot";
    case PoolError::kEmpty:
      return "empty slot";
    case PoolError::kTruncated:
      return "truncated record";
    case PoolError::kBadMagic:
      return "bad magic";
    case PoolError::kBadFormat:
      return "unknown format";
    case PoolError::kBadCrc:
      return "bad CRC";
    case PoolError::kOutOfRange:
      return "target out of range";
    case PoolError::kUnsigned:
      return "unsigned";
    case PoolError::kUnknownSigner:
      return "signed by an untrusted key";
    case PoolError::kBadSignature:
      return "bad signature";
    case PoolError::kStoreUnavailable:
      return "policy store unavailable";
    case PoolError::kActiveSlot:
      return "slot is active";
    case PoolError::kStoreFailed:
      return "store write failed";
    case PoolError::kStaleKey:
      return "key record not newer than the one held";
    case PoolError::kOrderDamaged:
      return "activation order damaged";
  }
  return "?";
}

std::uint16_t encode_pool_length(float length_m) {
  // NaN and negatives become 0, which no rest-length limit accepts.
  if (!(length_m > 0.0f)) return 0;
  const double units = std::round(static_cast<double>(length_m) / kPoolLengthUnit_m);
  return units >= 65535.0 ? std::uint16_t{65535} : static_cast<std::uint16_t>(units);
}

float decode_pool_length(std::uint16_t units) {
  return static_cast<float>(units * kPoolLengthUnit_m);
}

std::uint32_t pool_targets_crc32(const PoolTargets& targets_m) {
  const auto bytes = target_bytes(targets_m);
  return crc32(bytes);
}

Pool make_pool(std::uint32_t version, const PoolTargets& targets_m) {
  Pool p;
  p.version = version;
  for (int k = 0; k < pool::kCanonicalStates; ++k) {
    for (int r = 0; r < topo::kCables; ++r) {
      p.targets_m[k][r] = decode_pool_length(encode_pool_length(targets_m[k][r]));
    }
  }
  p.crc32 = pool_targets_crc32(p.targets_m);
  return p;
}

std::size_t serialize_pool(const PoolRecord& record, std::span<std::uint8_t> out) {
  if (out.size() < kPoolRecordBytes) return 0;
  put_u32(out, 0, kPoolMagic);
  put_u16(out, 4, kPoolFormatVersion);
  put_u16(out, 6, static_cast<std::uint16_t>(kPoolTargetCount));
  put_u32(out, 8, record.pool.version);
  const auto bytes = target_bytes(record.pool.targets_m);
  for (std::size_t i = 0; i < bytes.size(); ++i) out[kPoolTargetsOffset + i] = bytes[i];
  const auto& kind = record.provenance.origin_kind;
  for (std::size_t i = 0; i < kind.size(); ++i) {
    out[kPoolOriginKindOffset + i] = static_cast<std::uint8_t>(kind[i]);
  }
  copy_into(out, kPoolDigestOffset, record.provenance.digest);
  copy_into(out, kPoolKeyIdOffset, record.signature.key_id);
  copy_into(out, kPoolSignatureOffset, record.signature.ed25519);
  put_u32(out, kPoolCrcOffset, crc32(out.first(kPoolCrcOffset)));
  return kPoolRecordBytes;
}

std::size_t serialize_pool(const Pool& pool, std::span<std::uint8_t> out) {
  PoolRecord record;
  record.pool = pool;
  return serialize_pool(record, out);
}

namespace {

// Printable ASCII, then only NUL padding: anything else is not a record this firmware wrote.
bool valid_origin_kind(std::span<const std::uint8_t> kind) {
  bool padding = false;
  for (const std::uint8_t c : kind) {
    if (c == 0) {
      padding = true;
    } else if (padding || c < 0x20 || c > 0x7E) {
      return false;
    }
  }
  return true;
}

bool all_zero(std::span<const std::uint8_t> bytes) {
  for (const std::uint8_t b : bytes) {
    if (b != 0) return false;
  }
  return true;
}

}  // namespace

PoolError parse_pool_record(std::span<const std::uint8_t> bytes, const RestLengthLimits& limits,
                            PoolRecord& out) {
  if (bytes.empty()) return PoolError::kEmpty;
  if (bytes.size() < 8) return PoolError::kTruncated;
  if (get_u32(bytes, 0) != kPoolMagic) return PoolError::kBadMagic;
  const std::uint16_t format = get_u16(bytes, 4);
  // A record from before signed pools: whatever it holds, nobody vouches for it.
  if (format == kPoolUnsignedFormatVersion) return PoolError::kUnsigned;
  if (format != kPoolFormatVersion || get_u16(bytes, 6) != kPoolTargetCount) {
    return PoolError::kBadFormat;
  }
  if (bytes.size() < kPoolRecordBytes) return PoolError::kTruncated;
  if (bytes.size() > kPoolRecordBytes) return PoolError::kBadFormat;  // trailing bytes
  if (get_u32(bytes, kPoolCrcOffset) != crc32(bytes.first(kPoolCrcOffset))) {
    return PoolError::kBadCrc;
  }
  const auto kind = bytes.subspan(kPoolOriginKindOffset, kPoolOriginKindBytes);
  if (!valid_origin_kind(kind)) return PoolError::kBadFormat;
  const auto targets = bytes.subspan(kPoolTargetsOffset, kPoolTargetBytes);
  PoolRecord r;
  r.pool.version = get_u32(bytes, 8);
  r.pool.crc32 = crc32(targets);
  for (int k = 0; k < pool::kCanonicalStates; ++k) {
    for (int i = 0; i < topo::kCables; ++i) {
      const float t =
          decode_pool_length(get_u16(targets, 2 * static_cast<std::size_t>(k * topo::kCables + i)));
      if (t < limits.min_m || t > limits.max_m) return PoolError::kOutOfRange;
      r.pool.targets_m[k][i] = t;
    }
  }
  for (std::size_t i = 0; i < kind.size(); ++i) {
    r.provenance.origin_kind[i] = static_cast<char>(kind[i]);
  }
  copy_from(bytes, kPoolDigestOffset, r.provenance.digest);
  copy_from(bytes, kPoolKeyIdOffset, r.signature.key_id);
  copy_from(bytes, kPoolSignatureOffset, r.signature.ed25519);
  out = r;
  return all_zero(r.signature.key_id) ? PoolError::kUnsigned : PoolError::kOk;
}

PoolError parse_pool(std::span<const std::uint8_t> bytes, const RestLengthLimits& limits,
                     Pool& out) {
  // A format-1 record is kUnsigned without being parsed; only a parsed one counts as content.
  const bool current_format = bytes.size() >= 6 && get_u16(bytes, 4) == kPoolFormatVersion;
  PoolRecord record;
  PoolError e = parse_pool_record(bytes, limits, record);
  if (e == PoolError::kUnsigned) e = current_format ? PoolError::kOk : PoolError::kBadFormat;
  if (e == PoolError::kOk) out = record.pool;
  return e;
}

}  // namespace sb::fw
