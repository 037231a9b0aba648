#pragma once
// hal::PolicyStore backed by a directory: slot0.bin, slot1.bin and an `active` marker holding
// "0\n" or "1\n".
//
// Every write replaces a whole file the crash-safe way (write a temp file, fsync it, rename it
// over the old one, fsync the directory), so a reboot or kill at any point leaves either the old
// or the new content, never a torn file. Temp files a crash left behind are removed at open().
// Whether a slot holds a *valid* pool is for the firmware to check, not for the store.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>

#include "hal/linux/open_error.hpp"
#include "hal/policy_store.hpp"

namespace sb::hal {

class FilePolicyStore;

struct FilePolicyStoreOpenResult {
  std::unique_ptr<FilePolicyStore> store;  // null when opening failed
  OpenError error;
};

class FilePolicyStore final : public PolicyStore {
 public:
  // The directory must exist and be writable; the store does not create it, because a missing
  // one usually means a wrong path or an unmounted partition.
  static FilePolicyStoreOpenResult open(const char* directory);

  ~FilePolicyStore() override;
  FilePolicyStore(const FilePolicyStore&) = delete;
  FilePolicyStore& operator=(const FilePolicyStore&) = delete;

  // Read at open() and updated by activate(), so asking costs no I/O in the control step.
  // -1 when the marker is missing, unreadable or holds anything but a slot number.
  int active_slot() const override { return active_slot_; }
  // Copies min(out.size(), stored) bytes and returns the stored size, so a result larger than
  // out.size() means out was too small. 0 for an empty or missing slot, and for a slot file larger
  // than kPolicySlotBytes (not written by this store).
  std::size_t read(int slot, std::span<std::uint8_t> out) const override;
  // Refuses (false, old content kept) a bad slot number or more than kPolicySlotBytes. On a
  // storage failure returns false and empties the slot, as hal::PolicyStore promises.
  bool write(int slot, std::span<const std::uint8_t> bytes) override;
  bool activate(int slot) override;

  // The errno of the last failed write()/activate(), for diagnostics.
  int last_errno() const { return last_errno_; }

 private:
  explicit FilePolicyStore(int dir_fd);
  // Replaces name with bytes through tmp_name; returns 0 or the errno of the failing step.
  int replace_file(const char* name, const char* tmp_name, std::span<const std::uint8_t> bytes);
  int read_marker() const;

  int dir_fd_ = -1;
  int active_slot_ = -1;
  int last_errno_ = 0;
};

}  // namespace sb::hal
