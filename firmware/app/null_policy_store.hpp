#pragma once
// The store of a board started without --store: nothing is ever active, so StrutNode runs its
// built-in pool, and uploads are refused. It keeps no safety record, so the board stays stopped
// (an e-stop would not survive a restart), unless strut-fw was told --volatile-safety (a bench):
// then the record lives in RAM and a restart forgets it.
#include "hal/policy_store.hpp"
#include "hal/ram_record.hpp"

namespace sb::fw::app {

class NullPolicyStore final : public hal::PolicyStore {
 public:
  explicit NullPolicyStore(bool volatile_safety = false) : volatile_(volatile_safety) {}
  int active_slot() const override { return -1; }
  std::size_t read(int /*slot*/, std::span<std::uint8_t> /*out*/) const override { return 0; }
  bool write(int /*slot*/, std::span<const std::uint8_t> /*bytes*/) override { return false; }
  bool activate(int /*slot*/) override { return false; }
  std::size_t read_safety_record(std::span<std::uint8_t> out) const override {
    return safety_.read(out);
  }
  bool write_safety_record(std::span<const std::uint8_t> bytes) override {
    return volatile_ && safety_.write(bytes);
  }
  bool blank() const override { return volatile_ && !safety_.written(); }

 private:
  bool volatile_;
  hal::RamRecord<hal::kSafetyRecordMaxBytes> safety_;
};

}  // namespace sb::fw::app
