#include "firmware/safety/safety_record.hpp"

#include "hal/crc32.hpp"

namespace sb::fw {

namespace {

constexpr std::uint32_t kSafetyMagic = 0x53454253u;  // "SBES" read little-endian
constexpr std::uint8_t kSafetyFormat = 1;
constexpr std::size_t kCrcOffset = 8;

void put32(SafetyRecordBytes& b, std::size_t at, std::uint32_t v) {
  for (std::size_t i = 0; i < 4; ++i) b[at + i] = static_cast<std::uint8_t>(v >> (8 * i));
}

std::uint32_t get32(std::span<const std::uint8_t> b, std::size_t at) {
  std::uint32_t v = 0;
  for (std::size_t i = 0; i < 4; ++i) v |= static_cast<std::uint32_t>(b[at + i]) << (8 * i);
  return v;
}

}  // namespace

SafetyRecordBytes serialize_safety_record(const EstopRecord& r) {
  SafetyRecordBytes b{};
  put32(b, 0, kSafetyMagic);
  b[4] = kSafetyFormat;
  b[5] = r.latched ? 1 : 0;
  b[6] = r.source;
  b[7] = 0;
  put32(b, kCrcOffset, crc32(std::span<const std::uint8_t>(b.data(), kCrcOffset)));
  return b;
}

SafetyState parse_safety_record(std::span<const std::uint8_t> bytes, EstopRecord& out) {
  if (bytes.empty()) return SafetyState::kRecordMissing;
  if (bytes.size() != kSafetyRecordBytes) return SafetyState::kRecordDamaged;
  if (get32(bytes, 0) != kSafetyMagic || bytes[4] != kSafetyFormat || bytes[5] > 1 ||
      bytes[7] != 0 || get32(bytes, kCrcOffset) != crc32(bytes.first(kCrcOffset))) {
    return SafetyState::kRecordDamaged;
  }
  out = EstopRecord{.latched = bytes[5] == 1, .source = bytes[6]};
  return SafetyState::kOk;
}

PersistedEstop read_persisted_estop(const hal::PolicyStore& store) {
  PersistedEstop p;
  if (!store.available()) {
    p.state = SafetyState::kStoreUnavailable;
    return p;
  }
  std::array<std::uint8_t, hal::kSafetyRecordMaxBytes + 1> buffer{};
  const std::size_t n = store.read_safety_record(buffer);
  if (n == 0) {
    p.state = store.blank() ? SafetyState::kBlank : SafetyState::kRecordMissing;
    return p;
  }
  if (n > hal::kSafetyRecordMaxBytes) {
    p.state = SafetyState::kRecordDamaged;
    return p;
  }
  p.state = parse_safety_record(std::span<const std::uint8_t>(buffer.data(), n), p.record);
  return p;
}

bool write_persisted_estop(hal::PolicyStore& store, const EstopRecord& r) {
  const SafetyRecordBytes bytes = serialize_safety_record(r);
  return store.write_safety_record(bytes);
}

}  // namespace sb::fw
