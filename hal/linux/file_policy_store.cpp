#include "hal/linux/file_policy_store.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstring>
#include <new>

namespace sb::hal {

namespace {

constexpr std::array<const char*, kPolicySlots> kSlotNames = {"slot0.bin", "slot1.bin"};
constexpr std::array<const char*, kPolicySlots> kSlotTempNames = {"slot0.bin.tmp", "slot1.bin.tmp"};
constexpr const char* kMarkerName = "active";
constexpr const char* kMarkerTempName = "active.tmp";
// A short read or write moves at least one byte, and nothing here is larger than this.
constexpr int kMaxIoCalls = static_cast<int>(kPolicySlotBytes) + 2;

bool valid_slot(int slot) {
  return slot >= 0 && slot < kPolicySlots;
}

// Reads up to out.size() bytes; returns how many, or -1 with errno set.
ssize_t read_all(int fd, std::span<std::uint8_t> out) {
  std::size_t got = 0;
  for (int call = 0; call < kMaxIoCalls && got < out.size(); ++call) {
    const ssize_t n = ::read(fd, out.data() + got, out.size() - got);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return -1;
    if (n == 0) break;
    got += static_cast<std::size_t>(n);
  }
  return static_cast<ssize_t>(got);
}

int write_all(int fd, std::span<const std::uint8_t> bytes) {
  std::size_t put = 0;
  for (int call = 0; call < kMaxIoCalls && put < bytes.size(); ++call) {
    const ssize_t n = ::write(fd, bytes.data() + put, bytes.size() - put);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return errno;
    put += static_cast<std::size_t>(n);
  }
  return put == bytes.size() ? 0 : EIO;
}

}  // namespace

FilePolicyStoreOpenResult FilePolicyStore::open(const char* directory) {
  FilePolicyStoreOpenResult result;
  if (directory == nullptr || directory[0] == '\0') {
    set_open_error(result.error, EINVAL, "policy store: no directory given");
    return result;
  }
  const int fd = ::open(directory, O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) {
    const int err = errno;
    if (err == ENOENT) {
      set_open_error(result.error, err, "policy store directory '%s' does not exist", directory);
    } else if (err == ENOTDIR) {
      set_open_error(result.error, err, "policy store path '%s' is not a directory", directory);
    } else {
      set_open_error(result.error, err, "cannot open policy store directory '%s': %s", directory,
                     std::strerror(err));
    }
    return result;
  }
  if (faccessat(fd, ".", W_OK, AT_EACCESS) != 0) {
    const int err = errno;
    close(fd);
    set_open_error(result.error, err, "policy store directory '%s' is not writable: %s", directory,
                   std::strerror(err));
    return result;
  }
  // What a crash mid-write left behind; the rename never happened, so the old file stands.
  for (const char* tmp : kSlotTempNames) unlinkat(fd, tmp, 0);
  unlinkat(fd, kMarkerTempName, 0);

  result.store.reset(new (std::nothrow) FilePolicyStore(fd));
  if (!result.store) {
    close(fd);
    set_open_error(result.error, ENOMEM, "policy store '%s': out of memory", directory);
    return result;
  }
  result.store->active_slot_ = result.store->read_marker();
  return result;
}

FilePolicyStore::FilePolicyStore(int dir_fd) : dir_fd_(dir_fd) {}

FilePolicyStore::~FilePolicyStore() {
  if (dir_fd_ >= 0) close(dir_fd_);
}

int FilePolicyStore::read_marker() const {
  const int fd = openat(dir_fd_, kMarkerName, O_RDONLY | O_CLOEXEC);
  if (fd < 0) return -1;
  std::array<std::uint8_t, 4> text{};
  const ssize_t n = read_all(fd, text);
  close(fd);
  const bool newline_ok = n == 1 || (n == 2 && text[1] == '\n');
  if (!newline_ok || text[0] < '0' || text[0] >= '0' + kPolicySlots) return -1;
  return text[0] - '0';
}

std::size_t FilePolicyStore::read(int slot, std::span<std::uint8_t> out) const {
  if (!valid_slot(slot)) return 0;
  const int fd = openat(dir_fd_, kSlotNames[slot], O_RDONLY | O_CLOEXEC);
  if (fd < 0) return 0;
  // One byte more than a slot holds tells an oversize file from a full one.
  std::array<std::uint8_t, kPolicySlotBytes + 1> buffer{};
  const ssize_t n = read_all(fd, buffer);
  close(fd);
  if (n <= 0 || static_cast<std::size_t>(n) > kPolicySlotBytes) return 0;
  const auto stored = static_cast<std::size_t>(n);
  std::copy_n(buffer.begin(), std::min(stored, out.size()), out.begin());
  return stored;
}

bool FilePolicyStore::write(int slot, std::span<const std::uint8_t> bytes) {
  if (!valid_slot(slot) || bytes.size() > kPolicySlotBytes) {
    last_errno_ = valid_slot(slot) ? EFBIG : EINVAL;
    return false;
  }
  last_errno_ = replace_file(kSlotNames[slot], kSlotTempNames[slot], bytes);
  if (last_errno_ == 0) return true;
  // Best effort: whatever is left must not look like the content the caller asked for.
  unlinkat(dir_fd_, kSlotNames[slot], 0);
  fsync(dir_fd_);
  return false;
}

bool FilePolicyStore::activate(int slot) {
  if (!valid_slot(slot)) {
    last_errno_ = EINVAL;
    return false;
  }
  const std::array<std::uint8_t, 2> text = {static_cast<std::uint8_t>('0' + slot), '\n'};
  last_errno_ = replace_file(kMarkerName, kMarkerTempName, text);
  // After a failure the marker on disk is the old one or, if only the directory fsync failed,
  // the new one: believe the disk.
  active_slot_ = last_errno_ == 0 ? slot : read_marker();
  return last_errno_ == 0;
}

int FilePolicyStore::replace_file(const char* name, const char* tmp_name,
                                  std::span<const std::uint8_t> bytes) {
  const int fd = openat(dir_fd_, tmp_name, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return errno;
  int err = write_all(fd, bytes);
  if (err == 0 && fsync(fd) != 0) err = errno;
  if (close(fd) != 0 && err == 0) err = errno;
  if (err == 0 && renameat(dir_fd_, tmp_name, dir_fd_, name) != 0) err = errno;
  if (err != 0) {
    unlinkat(dir_fd_, tmp_name, 0);
    return err;
  }
  // The rename is durable only once the directory entry is on disk.
  return fsync(dir_fd_) == 0 ? 0 : errno;
}

}  // namespace sb::hal
