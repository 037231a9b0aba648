#pragma once
// Which pools a board accepts: every check between a record's bytes and the board running it.
// A pool must parse (pool.hpp) and carry an Ed25519 signature by a key the board trusts: the
// robot key compiled into the image (policies/generated_key.hpp) or the second key its store's
// key record holds (signed by the robot key, for rotation). The same checks run before a record
// is written (check_pool_record, store_pool_record: what the upload calls) and again at boot
// (select_boot_pool), so nothing the board did not accept can ever run. None of this allocates;
// the signature checks cost a fraction of a millisecond each, so they run at boot and upload,
// never in the control step.
#include <cstdint>
#include <span>

#include "firmware/config.hpp"
#include "firmware/control/key_record.hpp"
#include "firmware/control/pool.hpp"
#include "hal/policy_store.hpp"
#include "hal/signature_verifier.hpp"

namespace sb::fw {

struct PoolTrust {
  const hal::SignatureVerifier* verifier = nullptr;  // none: nothing verifies, nothing is trusted
  hal::PublicKey robot_key{};
  bool has_rotated_key = false;
  KeyRecord rotated{};  // valid when has_rotated_key
};

// The signature of a parsed record against the trusted keys: kOk, kUnsigned, kUnknownSigner or
// kBadSignature. `bytes` are the record's (the signed part is its first kPoolSignedBytes).
PoolError verify_pool_signature(std::span<const std::uint8_t> bytes, const PoolRecord& record,
                                const PoolTrust& trust);

// Everything a board checks before it writes a pool record; `out` (optional) gets it on kOk.
PoolError check_pool_record(std::span<const std::uint8_t> bytes, const RestLengthLimits& limits,
                            const PoolTrust& trust, PoolRecord* out = nullptr);

// The slot an upload writes: the one that is not active (0 when none is).
int inactive_slot(const hal::PolicyStore& store);

// check_pool_record, then the write: kActiveSlot for the active slot, kStoreFailed when the store
// refuses. Nothing is written unless every check passed.
PoolError store_pool_record(hal::PolicyStore& store, int slot, std::span<const std::uint8_t> bytes,
                            const RestLengthLimits& limits, const PoolTrust& trust);

// A key record the board would take: parsed, signed by the robot key (only the compiled-in key
// may introduce another), serial above the one held (so an old record cannot be replayed).
PoolError check_key_record(std::span<const std::uint8_t> bytes, const PoolTrust& trust,
                           KeyRecord* out = nullptr);
// check_key_record, then the store's write; on kOk `trust` uses the new key at once.
PoolError store_key_record(hal::PolicyStore& store, std::span<const std::uint8_t> bytes,
                           PoolTrust& trust);
// At boot: adopts the store's key record when it checks out. kEmpty when there is none (normal),
// else why it was refused (the board then trusts the robot key alone).
PoolError load_rotated_key(const hal::PolicyStore& store, PoolTrust& trust);

// What `slot` holds, judged by check_pool_record (kEmpty for an empty or invalid slot): what an
// activation checks against the version and CRC it was told. `scratch` holds one slot.
PoolError read_stored_pool(const hal::PolicyStore& store, int slot, const RestLengthLimits& limits,
                           const PoolTrust& trust, std::span<std::uint8_t> scratch,
                           PoolRecord& out);

struct BootPool {
  PoolError error = PoolError::kNoActiveSlot;  // why the newest activated slot is not run, or kOk
  int slot = -1;                               // the slot run; -1: the built-in pool
  PoolRecord record{};                         // valid when slot >= 0
};

// The newest activated slot (active, else previous) that holds a pool check_pool_record accepts;
// slot -1 when none does. `scratch` holds one slot (hal::kPolicySlotBytes).
BootPool select_boot_pool(const hal::PolicyStore& store, const RestLengthLimits& limits,
                          const PoolTrust& trust, std::span<std::uint8_t> scratch);

}  // namespace sb::fw
