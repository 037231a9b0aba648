#pragma once
// The store of a board whose --store directory could not be opened (read-only, unreadable,
// missing): like no store at all, except that it says so, and StrutNode reports it with
// kFaultPoolInvalid (PoolError::kStoreUnavailable) while it runs the built-in pool.
#include "hal/policy_store.hpp"

namespace sb::fw::app {

class UnavailablePolicyStore final : public hal::PolicyStore {
 public:
  int active_slot() const override { return -1; }
  bool available() const override { return false; }
  std::size_t read(int /*slot*/, std::span<std::uint8_t> /*out*/) const override { return 0; }
  bool write(int /*slot*/, std::span<const std::uint8_t> /*bytes*/) override { return false; }
  bool activate(int /*slot*/) override { return false; }
};

}  // namespace sb::fw::app
