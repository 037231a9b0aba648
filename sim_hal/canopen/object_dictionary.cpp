#include "sim_hal/canopen/object_dictionary.hpp"

namespace sb::sim {

using fw::canopen::SdoAbort;

void ObjectDictionary::add(OdEntry entry) {
  const std::uint32_t k = key(entry.index, entry.sub);
  defaults_[k] = entry.value;
  entries_[k] = std::move(entry);
}

const OdEntry* ObjectDictionary::find(std::uint16_t index, std::uint8_t sub) const {
  const auto it = entries_.find(key(index, sub));
  return it == entries_.end() ? nullptr : &it->second;
}

bool ObjectDictionary::has_index(std::uint16_t index) const {
  const auto it = entries_.lower_bound(key(index, 0));
  return it != entries_.end() && it->second.index == index;
}

SdoResult ObjectDictionary::locate(std::uint16_t index, std::uint8_t sub,
                                   const OdEntry*& entry) const {
  entry = find(index, sub);
  if (entry != nullptr) return std::nullopt;
  return has_index(index) ? SdoAbort::kSubIndexDoesNotExist : SdoAbort::kObjectDoesNotExist;
}

SdoResult ObjectDictionary::read(std::uint16_t index, std::uint8_t sub,
                                 std::vector<std::uint8_t>& bytes) const {
  const OdEntry* e = nullptr;
  if (SdoResult r = locate(index, sub, e)) return r;
  if (e->access == OdAccess::kWriteOnly) return SdoAbort::kWriteOnly;
  bytes.clear();
  if (e->size_bytes == 0) {
    bytes.assign(e->text.begin(), e->text.end());
  } else {
    for (int i = 0; i < e->size_bytes; ++i) {
      bytes.push_back(static_cast<std::uint8_t>(e->value >> (8 * i)));
    }
  }
  return std::nullopt;
}

SdoResult ObjectDictionary::write(std::uint16_t index, std::uint8_t sub,
                                  std::span<const std::uint8_t> bytes) {
  const OdEntry* found = nullptr;
  if (SdoResult r = locate(index, sub, found)) return r;
  if (found->access == OdAccess::kConst || found->access == OdAccess::kReadOnly) {
    return SdoAbort::kReadOnly;
  }
  // The dictionary holds no writable strings; a writable entry is a number.
  if (found->size_bytes == 0) return SdoAbort::kUnsupportedAccess;
  if (bytes.size() > found->size_bytes) return SdoAbort::kLengthTooHigh;
  if (bytes.size() < found->size_bytes) return SdoAbort::kLengthTooLow;
  std::uint32_t value = 0;
  for (std::size_t i = 0; i < bytes.size(); ++i) {
    value |= static_cast<std::uint32_t>(bytes[i]) << (8 * i);
  }
  return store(entries_.at(key(index, sub)), value);
}

SdoResult ObjectDictionary::write_from_pdo(std::uint16_t index, std::uint8_t sub,
                                           std::uint32_t value) {
  const OdEntry* found = nullptr;
  if (SdoResult r = locate(index, sub, found)) return r;
  return store(entries_.at(key(index, sub)), value);
}

SdoResult ObjectDictionary::store(OdEntry& entry, std::uint32_t value) {
  if (entry.check) {
    if (SdoResult r = entry.check(value)) return r;
  }
  entry.value = value;
  if (entry.on_write) entry.on_write(value);
  return std::nullopt;
}

std::uint32_t ObjectDictionary::get(std::uint16_t index, std::uint8_t sub) const {
  const OdEntry* e = find(index, sub);
  return e == nullptr ? 0 : e->value;
}

std::int32_t ObjectDictionary::get_signed(std::uint16_t index, std::uint8_t sub) const {
  const OdEntry* e = find(index, sub);
  if (e == nullptr) return 0;
  switch (e->size_bytes) {
    case 1:
      return static_cast<std::int8_t>(e->value & 0xFFu);
    case 2:
      return static_cast<std::int16_t>(e->value & 0xFFFFu);
    default:
      return static_cast<std::int32_t>(e->value);
  }
}

void ObjectDictionary::set(std::uint16_t index, std::uint8_t sub, std::uint32_t value) {
  const auto it = entries_.find(key(index, sub));
  if (it != entries_.end()) it->second.value = value;
}

void ObjectDictionary::reset_to_defaults(std::uint16_t first_index, std::uint16_t last_index) {
  for (auto& [k, entry] : entries_) {
    if (entry.index >= first_index && entry.index <= last_index) entry.value = defaults_.at(k);
  }
}

}  // namespace sb::sim
