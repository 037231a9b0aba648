#pragma once
// The store of a board started without --store: nothing is ever active, so StrutNode runs its
// built-in pool (normal, not a fault), and uploads are refused. The signed commands' counter lives
// in RAM: without a store a restarted board forgets it, so a command recorded before the restart
// could be replayed to it once (with a store, the counter survives).
#include "hal/policy_store.hpp"

namespace sb::fw::app {

class NullPolicyStore final : public hal::PolicyStore {
 public:
  int active_slot() const override { return -1; }
  std::size_t read(int /*slot*/, std::span<std::uint8_t> /*out*/) const override { return 0; }
  bool write(int /*slot*/, std::span<const std::uint8_t> /*bytes*/) override { return false; }
  bool activate(int /*slot*/) override { return false; }
  std::uint32_t command_counter() const override { return counter_; }
  bool write_command_counter(std::uint32_t counter) override {
    counter_ = counter;
    return true;
  }

 private:
  std::uint32_t counter_ = 0;
};

}  // namespace sb::fw::app
