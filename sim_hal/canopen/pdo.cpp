#include "sim_hal/canopen/pdo.hpp"

namespace sb::sim {

namespace co = fw::canopen;
using co::SdoAbort;

namespace {

constexpr std::uint32_t kCobIdExtended = 1u << 29;
constexpr std::uint32_t kCobIdMask = 0x7FFu;

PdoMapped decode_entry(std::uint32_t v) {
  return {static_cast<std::uint16_t>(v >> 16), static_cast<std::uint8_t>(v >> 8),
          static_cast<std::uint8_t>(v)};
}

SdoResult check_mappable(const ObjectDictionary& od, OdPdo direction, std::uint32_t raw) {
  if (raw == 0) return std::nullopt;  // an empty entry
  const PdoMapped m = decode_entry(raw);
  const OdEntry* e = od.find(m.index, m.sub);
  if (e == nullptr || e->pdo != direction || e->size_bytes == 0 || m.bits != e->size_bytes * 8) {
    return SdoAbort::kCannotMapToPdo;
  }
  return std::nullopt;
}

}  // namespace

bool pdo_valid(const ObjectDictionary& od, const PdoObjects& pdo) {
  return (od.get(pdo.comm_index, 1) & co::kPdoCobIdInvalid) == 0;
}

std::uint16_t pdo_cob_id(const ObjectDictionary& od, const PdoObjects& pdo) {
  return static_cast<std::uint16_t>(od.get(pdo.comm_index, 1) & kCobIdMask);
}

std::vector<PdoMapped> pdo_mapping(const ObjectDictionary& od, const PdoObjects& pdo) {
  std::vector<PdoMapped> out;
  const std::uint32_t n = od.get(pdo.mapping_index, 0);
  for (std::uint32_t i = 1; i <= n; ++i) {
    const std::uint32_t raw = od.get(pdo.mapping_index, static_cast<std::uint8_t>(i));
    if (raw != 0) out.push_back(decode_entry(raw));
  }
  return out;
}

int pdo_length_bytes(const std::vector<PdoMapped>& mapping) {
  int bits = 0;
  for (const PdoMapped& m : mapping) bits += m.bits;
  return (bits + 7) / 8;
}

void add_pdo_objects(ObjectDictionary& od, const PdoObjects& pdo, std::uint32_t default_cob_id,
                     std::span<const PdoMapped> default_mapping) {
  ObjectDictionary* dict = &od;
  const PdoObjects p = pdo;
  od.add(
      {.index = pdo.comm_index, .sub = 0, .size_bytes = 1, .access = OdAccess::kConst, .value = 2});
  od.add({.index = pdo.comm_index,
          .sub = 1,
          .size_bytes = 4,
          .access = OdAccess::kReadWrite,
          .value = default_cob_id,
          .check = [dict, p](std::uint32_t v) -> SdoResult {
            if ((v & kCobIdExtended) != 0) return SdoAbort::kInvalidValue;
            const std::uint32_t now = dict->get(p.comm_index, 1);
            const bool valid_now = (now & co::kPdoCobIdInvalid) == 0;
            const bool valid_next = (v & co::kPdoCobIdInvalid) == 0;
            if (valid_now && valid_next && (v & kCobIdMask) != (now & kCobIdMask)) {
              return SdoAbort::kInvalidValue;
            }
            return std::nullopt;
          }});
  od.add({.index = pdo.comm_index,
          .sub = 2,
          .size_bytes = 1,
          .access = OdAccess::kReadWrite,
          .value = co::kPdoTransmissionSyncEvery,
          .check = [](std::uint32_t v) -> SdoResult {
            if (v != co::kPdoTransmissionSyncEvery) return SdoAbort::kInvalidValue;
            return std::nullopt;
          }});

  od.add({.index = pdo.mapping_index,
          .sub = 0,
          .size_bytes = 1,
          .access = OdAccess::kReadWrite,
          .value = static_cast<std::uint32_t>(default_mapping.size()),
          .check = [dict, p](std::uint32_t n) -> SdoResult {
            if (pdo_valid(*dict, p)) return SdoAbort::kUnsupportedAccess;
            if (n > kPdoMaxEntries) return SdoAbort::kValueTooHigh;
            int bits = 0;
            for (std::uint32_t i = 1; i <= n; ++i) {
              const std::uint32_t raw = dict->get(p.mapping_index, static_cast<std::uint8_t>(i));
              if (SdoResult r = check_mappable(*dict, p.direction, raw)) return r;
              bits += static_cast<int>(raw & 0xFFu);
            }
            if (bits > kPdoMaxBits) return SdoAbort::kPdoLengthExceeded;
            return std::nullopt;
          }});
  for (int i = 1; i <= kPdoMaxEntries; ++i) {
    const std::size_t k = static_cast<std::size_t>(i - 1);
    const std::uint32_t def =
        k < default_mapping.size()
            ? co::pdo_map_entry(default_mapping[k].index, default_mapping[k].sub,
                                default_mapping[k].bits)
            : 0;
    od.add({.index = pdo.mapping_index,
            .sub = static_cast<std::uint8_t>(i),
            .size_bytes = 4,
            .access = OdAccess::kReadWrite,
            .value = def,
            .check = [dict, p](std::uint32_t raw) -> SdoResult {
              if (pdo_valid(*dict, p) || dict->get(p.mapping_index, 0) != 0) {
                return SdoAbort::kUnsupportedAccess;
              }
              return check_mappable(*dict, p.direction, raw);
            }});
  }
}

hal::CanFrame pack_tpdo(const ObjectDictionary& od, const PdoObjects& pdo) {
  hal::CanFrame f;
  f.id = pdo_cob_id(od, pdo);
  std::size_t at = 0;
  for (const PdoMapped& m : pdo_mapping(od, pdo)) {
    const std::uint32_t v = od.get(m.index, m.sub);
    for (int b = 0; b < m.bits / 8 && at < f.data.size(); ++b) {
      f.data[at++] = static_cast<std::uint8_t>(v >> (8 * b));
    }
  }
  f.dlc = static_cast<std::uint8_t>(at);
  return f;
}

bool unpack_rpdo(ObjectDictionary& od, const PdoObjects& pdo, std::span<const std::uint8_t> data) {
  const std::vector<PdoMapped> mapping = pdo_mapping(od, pdo);
  if (data.size() < static_cast<std::size_t>(pdo_length_bytes(mapping))) return false;
  std::size_t at = 0;
  for (const PdoMapped& m : mapping) {
    std::uint32_t v = 0;
    for (int b = 0; b < m.bits / 8; ++b) v |= static_cast<std::uint32_t>(data[at++]) << (8 * b);
    // A value the object refuses is dropped; the others of the PDO still take effect.
    (void)od.write_from_pdo(m.index, m.sub, v);
  }
  return true;
}

}  // namespace sb::sim
