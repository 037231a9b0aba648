#include "firmware/control/pool_trust.hpp"

namespace sb::fw {
namespace {

// The key named by `signer`, or null when the board does not trust one by that id.
const hal::PublicKey* trusted_key(const PoolTrust& trust, const KeyId& signer) {
  if (key_id_of(trust.robot_key) == signer) return &trust.robot_key;
  if (trust.has_rotated_key && key_id_of(trust.rotated.key) == signer) return &trust.rotated.key;
  return nullptr;
}

bool verify(const PoolTrust& trust, std::span<const std::uint8_t> message,
            const hal::Signature& signature, const hal::PublicKey& key) {
  return trust.verifier != nullptr && trust.verifier->verify(message, signature, key);
}

}  // namespace

PoolError verify_pool_signature(std::span<const std::uint8_t> bytes, const PoolRecord& record,
                                const PoolTrust& trust) {
  const KeyId& signer = record.signature.key_id;
  if (signer == KeyId{}) return PoolError::kUnsigned;
  const hal::PublicKey* key = trusted_key(trust, signer);
  if (key == nullptr) return PoolError::kUnknownSigner;
  if (bytes.size() < kPoolSignedBytes) return PoolError::kTruncated;
  return verify(trust, bytes.first(kPoolSignedBytes), record.signature.ed25519, *key)
             ? PoolError::kOk
             : PoolError::kBadSignature;
}

PoolError check_pool_record(std::span<const std::uint8_t> bytes, const RestLengthLimits& limits,
                            const PoolTrust& trust, PoolRecord* out) {
  PoolRecord record;
  PoolError e = parse_pool_record(bytes, limits, record);
  if (e != PoolError::kOk) return e;
  e = verify_pool_signature(bytes, record, trust);
  if (e == PoolError::kOk && out != nullptr) *out = record;
  return e;
}

int inactive_slot(const hal::PolicyStore& store) {
  return store.active_slot() == 0 ? 1 : 0;
}

PoolError store_pool_record(hal::PolicyStore& store, int slot, std::span<const std::uint8_t> bytes,
                            const RestLengthLimits& limits, const PoolTrust& trust) {
  if (!store.available()) return PoolError::kStoreUnavailable;
  if (slot == store.active_slot()) return PoolError::kActiveSlot;
  const PoolError e = check_pool_record(bytes, limits, trust);
  if (e != PoolError::kOk) return e;
  return store.write(slot, bytes) ? PoolError::kOk : PoolError::kStoreFailed;
}

PoolError check_key_record(std::span<const std::uint8_t> bytes, const PoolTrust& trust,
                           KeyRecord* out) {
  KeyRecord record;
  const PoolError e = parse_key_record(bytes, record);
  if (e != PoolError::kOk) return e;
  if (record.signer != key_id_of(trust.robot_key)) return PoolError::kUnknownSigner;
  if (!verify(trust, bytes.first(kKeyRecordSignedBytes), record.signature, trust.robot_key)) {
    return PoolError::kBadSignature;
  }
  if (trust.has_rotated_key && record.serial <= trust.rotated.serial) return PoolError::kStaleKey;
  if (out != nullptr) *out = record;
  return PoolError::kOk;
}

PoolError store_key_record(hal::PolicyStore& store, std::span<const std::uint8_t> bytes,
                           PoolTrust& trust) {
  if (!store.available()) return PoolError::kStoreUnavailable;
  KeyRecord record;
  const PoolError e = check_key_record(bytes, trust, &record);
  if (e != PoolError::kOk) return e;
  if (!store.write_key_record(bytes)) return PoolError::kStoreFailed;
  trust.rotated = record;
  trust.has_rotated_key = true;
  return PoolError::kOk;
}

PoolError load_rotated_key(const hal::PolicyStore& store, PoolTrust& trust) {
  trust.has_rotated_key = false;
  std::array<std::uint8_t, kKeyRecordBytes + 1> buffer{};
  std::size_t n = store.read_key_record(buffer);
  if (n > buffer.size()) n = buffer.size();  // oversize: kept too long to be a record
  KeyRecord record;
  const PoolError e = check_key_record(std::span(buffer.data(), n), trust, &record);
  if (e == PoolError::kOk) {
    trust.rotated = record;
    trust.has_rotated_key = true;
  }
  return e;
}

PoolError read_stored_pool(const hal::PolicyStore& store, int slot, const RestLengthLimits& limits,
                           const PoolTrust& trust, std::span<std::uint8_t> scratch,
                           PoolRecord& out) {
  if (slot < 0 || slot >= hal::kPolicySlots) return PoolError::kEmpty;
  std::size_t n = store.read(slot, scratch);
  if (n > scratch.size()) n = scratch.size();  // oversize: kept too long to be a record
  return check_pool_record(scratch.first(n), limits, trust, &out);
}

BootPool select_boot_pool(const hal::PolicyStore& store, const RestLengthLimits& limits,
                          const PoolTrust& trust, std::span<std::uint8_t> scratch) {
  BootPool boot;
  if (!store.available()) {
    boot.error = PoolError::kStoreUnavailable;
    return boot;
  }
  if (store.order_damaged()) {
    boot.error = PoolError::kOrderDamaged;
    return boot;
  }
  const int order[2] = {store.active_slot(), store.previous_slot()};
  for (int i = 0; i < 2; ++i) {
    const int slot = order[i];
    if (slot < 0) break;
    const PoolError e = read_stored_pool(store, slot, limits, trust, scratch, boot.record);
    // The newest slot's verdict is the one reported, whichever slot ends up running.
    if (i == 0) boot.error = e;
    if (e == PoolError::kOk) {
      boot.slot = slot;
      return boot;
    }
  }
  return boot;
}

}  // namespace sb::fw
