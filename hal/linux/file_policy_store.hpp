#pragma once
// hal::PolicyStore backed by a directory: slot0.bin, slot1.bin, key.bin, safety (the e-stop
// latch's record, the firmware's format) and an `active` marker holding the activation order,
// newest first, and its CRC-32: "1 0 crc32=xxxxxxxx\n" (slot 1 active, slot 0 before it), "0 ...",
// or "- ..." (nothing active: the built-in pool). A marker that does not check is damaged.
//
// Every change replaces a whole file the crash-safe way (write a temp file, fsync it, rename it
// over the old one, fsync the directory), so a power cut at any byte leaves either the old or the
// new content, never a torn file, and a failed write leaves the old file in place. Rewriting the
// previous slot first drops it from the marker, so a crash mid-write can never make a slot whose
// content was never activated the fallback. Temp files a crash left behind are removed at open().
// Whether a slot holds a *valid* pool is for the firmware to check, not for the store.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>

#include "hal/linux/file_ops.hpp"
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
  // one usually means a wrong path or an unmounted partition. `ops` outlives the store.
  static FilePolicyStoreOpenResult open(const char* directory, FileOps& ops = posix_file_ops());

  ~FilePolicyStore() override;
  FilePolicyStore(const FilePolicyStore&) = delete;
  FilePolicyStore& operator=(const FilePolicyStore&) = delete;

  // Read at open() and updated by activate(), so asking costs no I/O in the control step. A
  // missing, unreadable or malformed marker means nothing is active.
  int active_slot() const override { return order_[0]; }
  int previous_slot() const override { return order_[1]; }
  // Copies min(out.size(), stored) bytes and returns the stored size, so a result larger than
  // out.size() means out was too small. 0 for an empty or missing slot, and for a slot file larger
  // than kPolicySlotBytes (not written by this store).
  std::size_t read(int slot, std::span<std::uint8_t> out) const override;
  // Refuses (false, old content kept) a bad slot number (EINVAL), the active slot (EBUSY) or more
  // than kPolicySlotBytes (EFBIG). On a storage failure returns false; the old file stays.
  bool write(int slot, std::span<const std::uint8_t> bytes) override;
  bool activate(int slot) override;
  bool activate_builtin() override;
  std::size_t read_key_record(std::span<std::uint8_t> out) const override;
  bool write_key_record(std::span<const std::uint8_t> bytes) override;
  bool order_damaged() const override { return order_damaged_; }
  std::size_t read_safety_record(std::span<std::uint8_t> out) const override;
  bool write_safety_record(std::span<const std::uint8_t> bytes) override;
  // None of the store's files was there at open(): a new board's directory.
  bool blank() const override { return blank_; }

  // The errno of the last failed write()/activate(), for diagnostics.
  int last_errno() const { return last_errno_; }

 private:
  FilePolicyStore(FileOps& ops, int dir_fd);
  // Replaces name with bytes through tmp_name; returns 0 or the errno of the failing step.
  int replace_file(const char* name, const char* tmp_name, std::span<const std::uint8_t> bytes);
  std::size_t read_file(const char* name, std::span<std::uint8_t> out) const;
  // A whole record file, refused (EFBIG) above max_bytes; the old file stays on any failure.
  bool write_record(const char* name, const char* tmp_name, std::span<const std::uint8_t> bytes,
                    std::size_t max_bytes);
  // Writes the marker for `order`; on success adopts it, on failure believes the disk.
  bool write_order(int newest, int previous);
  void read_marker();

  FileOps& ops_;
  int dir_fd_ = -1;
  int order_[2] = {-1, -1};  // activation order, newest first; -1: none
  int last_errno_ = 0;
  bool order_damaged_ = false;
  bool blank_ = false;
};

}  // namespace sb::hal
