#pragma once
// Non-volatile storage for policy pools: two slots (A/B), the order in which they were activated,
// and one key record (the robot's second, rotated-in public key), so an upload can fill the
// inactive slot and activation is a single atomic step.
//
// "Newest" is the activation order, not the pool version: active_slot() is the slot activated
// last, previous_slot() the one active before it whose content has not been rewritten since. A
// board runs the newest of them that holds a valid pool, else its built-in pool; so a rollback
// (activate the previous slot) sticks across a reboot, and a slot that was written but never
// activated is never run. The store does not judge content: validating a pool is the firmware's.
#include <cstddef>
#include <cstdint>
#include <span>

namespace sb::hal {

inline constexpr int kPolicySlots = 2;
// Room for a signed pool record (232 bytes, firmware/control/pool.hpp) with space to grow.
inline constexpr std::size_t kPolicySlotBytes = 512;
// The key record (firmware/control/key_record.hpp, 120 bytes) fits the same bound.
inline constexpr std::size_t kKeyRecordMaxBytes = kPolicySlotBytes;
// Room for the board's safety record (firmware/safety/safety_record.hpp, 12 bytes).
inline constexpr std::size_t kSafetyRecordMaxBytes = 64;

class PolicyStore {
 public:
  virtual ~PolicyStore() = default;
  // The slot activated last, or -1 when none is (a fresh board, or rolled back to the built-in
  // pool): the board then uses its built-in pool.
  virtual int active_slot() const = 0;
  // The slot that was active before active_slot(), unchanged since; -1 when there is none.
  virtual int previous_slot() const { return -1; }
  // False when the backing storage could not be opened at all: nothing is active then, writes
  // fail, and the board reports it (kFaultPoolInvalid) while it runs the built-in pool.
  virtual bool available() const { return true; }
  // Copies a slot's stored bytes into out; returns how many were stored (0: empty).
  virtual std::size_t read(int slot, std::span<std::uint8_t> out) const = 0;
  // Replaces a slot's content. Refuses (false) the active slot. On a storage failure returns
  // false and the slot keeps what it held before; it is no longer previous_slot() then.
  virtual bool write(int slot, std::span<const std::uint8_t> bytes) = 0;
  // Makes a slot active (the old active one becomes previous); it survives a reboot. Returns
  // false on a storage failure, the old order kept.
  virtual bool activate(int slot) = 0;
  // Nothing active: the board runs its built-in pool after the next boot.
  virtual bool activate_builtin() { return false; }
  // The stored activation order could not be read back as written (a damaged file): nothing is
  // active, and the board says why instead of guessing which slot was meant.
  virtual bool order_damaged() const { return false; }
  // The stored key record, as read() (0: none); and its replacement, as write(), kept on failure.
  virtual std::size_t read_key_record(std::span<std::uint8_t> /*out*/) const { return 0; }
  virtual bool write_key_record(std::span<const std::uint8_t> /*bytes*/) { return false; }
  // The safety record (the e-stop latch), as read() (0: none) and write(), kept on failure. Its
  // content is the firmware's to judge; a store that cannot keep it leaves the board stopped.
  virtual std::size_t read_safety_record(std::span<std::uint8_t> /*out*/) const { return 0; }
  virtual bool write_safety_record(std::span<const std::uint8_t> /*bytes*/) { return false; }
  // Nothing had ever been written to the store when it was opened: a new board, whose missing
  // safety record is not a lost one.
  virtual bool blank() const { return false; }
};

}  // namespace sb::hal
