#pragma once
// Non-volatile storage for policy pools: two slots (A/B) and a marker saying which one is active,
// so an upload can fill the inactive slot and activation is a single atomic step.
#include <cstddef>
#include <cstdint>
#include <span>

namespace sb::hal {

inline constexpr int kPolicySlots = 2;
inline constexpr std::size_t kPolicySlotBytes = 512;

class PolicyStore {
 public:
  virtual ~PolicyStore() = default;
  // The active slot, or -1 when none has been activated (the board then uses its built-in pool).
  virtual int active_slot() const = 0;
  // Copies a slot's stored bytes into out; returns how many were stored (0: empty).
  virtual std::size_t read(int slot, std::span<std::uint8_t> out) const = 0;
  // Replaces a slot's content. Returns false on a storage failure; the slot is then empty.
  virtual bool write(int slot, std::span<const std::uint8_t> bytes) = 0;
  // Makes a slot active; it survives a reboot. Returns false on a storage failure.
  virtual bool activate(int slot) = 0;
};

}  // namespace sb::hal
