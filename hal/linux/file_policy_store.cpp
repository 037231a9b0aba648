#include "hal/linux/file_policy_store.hpp"

#include <fcntl.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstring>
#include <iterator>
#include <new>
#include <string_view>

#include "hal/crc32.hpp"

namespace sb::hal {

namespace {

constexpr std::array<const char*, kPolicySlots> kSlotNames = {"slot0.bin", "slot1.bin"};
constexpr std::array<const char*, kPolicySlots> kSlotTempNames = {"slot0.bin.tmp", "slot1.bin.tmp"};
constexpr const char* kMarkerName = "active";
constexpr const char* kMarkerTempName = "active.tmp";
constexpr const char* kKeyName = "key.bin";
constexpr const char* kKeyTempName = "key.bin.tmp";
constexpr const char* kSafetyName = "safety";
constexpr const char* kSafetyTempName = "safety.tmp";
// Every file the store keeps: a directory with none of them is a new board's. "counter" held the
// signed commands' counter before they took challenges; a store that has one is not blank.
constexpr std::array<const char*, 6> kStoreFiles = {kSlotNames[0], kSlotNames[1], kMarkerName,
                                                    kKeyName,      "counter",     kSafetyName};
// The marker's checksum field: " crc32=" and eight lowercase hex digits of the order's text.
constexpr std::string_view kMarkerCrcTag = " crc32=";
constexpr std::size_t kMarkerCrcDigits = 8;
// The longest valid marker, "1 0 crc32=xxxxxxxx\n", and one byte more to tell a longer file.
constexpr std::size_t kMarkerReadBytes = 3 + kMarkerCrcTag.size() + kMarkerCrcDigits + 2;
// A short read or write moves at least one byte, and nothing here is larger than this.
constexpr int kMaxIoCalls = static_cast<int>(kPolicySlotBytes) + 2;

bool valid_slot(int slot) {
  return slot >= 0 && slot < kPolicySlots;
}

// Reads up to out.size() bytes; returns how many, or -1 with errno set.
ssize_t read_all(FileOps& ops, int fd, std::span<std::uint8_t> out) {
  std::size_t got = 0;
  for (int call = 0; call < kMaxIoCalls && got < out.size(); ++call) {
    const ssize_t n = ops.read(fd, out.data() + got, out.size() - got);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return -1;
    if (n == 0) break;
    got += static_cast<std::size_t>(n);
  }
  return static_cast<ssize_t>(got);
}

int write_all(FileOps& ops, int fd, std::span<const std::uint8_t> bytes) {
  std::size_t put = 0;
  for (int call = 0; call < kMaxIoCalls && put < bytes.size(); ++call) {
    const ssize_t n = ops.write(fd, bytes.data() + put, bytes.size() - put);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return errno;
    put += static_cast<std::size_t>(n);
  }
  return put == bytes.size() ? 0 : EIO;
}

bool slot_digit(std::uint8_t c) {
  return c >= '0' && c < '0' + kPolicySlots;
}

constexpr char kHexDigits[] = "0123456789abcdef";

// The order's text: "1 0", "0", or "-" (nothing active).
std::size_t order_text(int newest, int previous, std::span<std::uint8_t, 3> out) {
  if (newest < 0) {
    out[0] = '-';
    return 1;
  }
  out[0] = static_cast<std::uint8_t>('0' + newest);
  if (previous < 0) return 1;
  out[1] = ' ';
  out[2] = static_cast<std::uint8_t>('0' + previous);
  return 3;
}

}  // namespace

FilePolicyStoreOpenResult FilePolicyStore::open(const char* directory, FileOps& ops) {
  FilePolicyStoreOpenResult result;
  if (directory == nullptr || directory[0] == '\0') {
    set_open_error(result.error, EINVAL, "policy store: no directory given");
    return result;
  }
  const int fd = ops.open_directory(directory);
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
  if (ops.access_writable(fd) != 0) {
    const int err = errno;
    ops.close(fd);
    set_open_error(result.error, err, "policy store directory '%s' is not writable: %s", directory,
                   std::strerror(err));
    return result;
  }
  // What a crash mid-write left behind; the rename never happened, so the old file stands.
  for (const char* tmp : kSlotTempNames) ops.unlinkat(fd, tmp);
  ops.unlinkat(fd, kMarkerTempName);
  ops.unlinkat(fd, kKeyTempName);
  ops.unlinkat(fd, kSafetyTempName);

  result.store.reset(new (std::nothrow) FilePolicyStore(ops, fd));
  if (!result.store) {
    ops.close(fd);
    set_open_error(result.error, ENOMEM, "policy store '%s': out of memory", directory);
    return result;
  }
  result.store->read_marker();
  result.store->blank_ = true;
  for (const char* name : kStoreFiles) {
    const int f = ops.openat(fd, name, O_RDONLY, 0);
    // Anything but "not there" (a file we cannot open, say) is not a blank store.
    if (f >= 0 || errno != ENOENT) result.store->blank_ = false;
    if (f >= 0) ops.close(f);
  }
  return result;
}

FilePolicyStore::FilePolicyStore(FileOps& ops, int dir_fd) : ops_(ops), dir_fd_(dir_fd) {}

FilePolicyStore::~FilePolicyStore() {
  if (dir_fd_ >= 0) ops_.close(dir_fd_);
}

void FilePolicyStore::read_marker() {
  order_[0] = order_[1] = -1;
  order_damaged_ = false;
  std::array<std::uint8_t, kMarkerReadBytes> text{};
  const std::size_t n = read_file(kMarkerName, text);
  // Anything but an order, its checksum and a newline is damaged: the built-in pool runs. Only a
  // marker that is not there at all is no damage: nothing was ever activated.
  order_damaged_ = true;
  if (n == 0) {
    const int fd = ops_.openat(dir_fd_, kMarkerName, O_RDONLY, 0);
    if (fd >= 0) {
      ops_.close(fd);
    } else if (errno == ENOENT) {
      order_damaged_ = false;
    }
    return;
  }
  std::size_t len = n;
  if (len > text.size() - 1 || text[len - 1] != '\n') return;
  --len;
  if (len < kMarkerCrcTag.size() + kMarkerCrcDigits) return;
  const std::size_t order_len = len - kMarkerCrcTag.size() - kMarkerCrcDigits;
  const std::span<const std::uint8_t> order(text.data(), order_len);
  const std::span<const std::uint8_t> tag(text.data() + order_len, kMarkerCrcTag.size());
  if (!std::equal(tag.begin(), tag.end(), kMarkerCrcTag.begin())) return;
  std::uint32_t crc = 0;
  for (std::size_t i = 0; i < kMarkerCrcDigits; ++i) {
    const std::uint8_t c = text[order_len + kMarkerCrcTag.size() + i];
    const char* digit = std::find(std::begin(kHexDigits), std::end(kHexDigits) - 1, c);
    if (digit == std::end(kHexDigits) - 1) return;
    crc = (crc << 4) | static_cast<std::uint32_t>(digit - kHexDigits);
  }
  if (crc != crc32(order)) return;
  if (order_len == 1 && order[0] == '-') {
    order_damaged_ = false;
  } else if (order_len == 1 && slot_digit(order[0])) {
    order_[0] = order[0] - '0';
    order_damaged_ = false;
  } else if (order_len == 3 && slot_digit(order[0]) && order[1] == ' ' && slot_digit(order[2]) &&
             order[0] != order[2]) {
    order_[0] = order[0] - '0';
    order_[1] = order[2] - '0';
    order_damaged_ = false;
  }
}

std::size_t FilePolicyStore::read_file(const char* name, std::span<std::uint8_t> out) const {
  const int fd = ops_.openat(dir_fd_, name, O_RDONLY, 0);
  if (fd < 0) return 0;
  // One byte more than a slot holds tells an oversize file from a full one.
  std::array<std::uint8_t, kPolicySlotBytes + 1> buffer{};
  const ssize_t n = read_all(ops_, fd, buffer);
  ops_.close(fd);
  if (n <= 0 || static_cast<std::size_t>(n) > kPolicySlotBytes) return 0;
  const auto stored = static_cast<std::size_t>(n);
  std::copy_n(buffer.begin(), std::min(stored, out.size()), out.begin());
  return stored;
}

std::size_t FilePolicyStore::read(int slot, std::span<std::uint8_t> out) const {
  if (!valid_slot(slot)) return 0;
  return read_file(kSlotNames[slot], out);
}

bool FilePolicyStore::write(int slot, std::span<const std::uint8_t> bytes) {
  if (!valid_slot(slot)) {
    last_errno_ = EINVAL;
    return false;
  }
  if (bytes.size() > kPolicySlotBytes) {
    last_errno_ = EFBIG;
    return false;
  }
  if (slot == order_[0]) {
    last_errno_ = EBUSY;  // the board may be running it; only the inactive slot is written
    return false;
  }
  // Out of the fallback order before its content changes, so no crash can leave new, never
  // activated content as the fallback.
  if (slot == order_[1] && !write_order(order_[0], -1)) return false;
  last_errno_ = replace_file(kSlotNames[slot], kSlotTempNames[slot], bytes);
  return last_errno_ == 0;
}

bool FilePolicyStore::activate(int slot) {
  if (!valid_slot(slot)) {
    last_errno_ = EINVAL;
    return false;
  }
  return write_order(slot, order_[0] == slot ? order_[1] : order_[0]);
}

bool FilePolicyStore::activate_builtin() {
  return write_order(-1, -1);
}

bool FilePolicyStore::write_order(int newest, int previous) {
  std::array<std::uint8_t, kMarkerReadBytes> text{};
  std::size_t n = order_text(newest, previous, std::span<std::uint8_t, 3>(text.data(), 3));
  std::uint32_t crc = crc32(std::span<const std::uint8_t>(text.data(), n));
  for (const char c : kMarkerCrcTag) text[n++] = static_cast<std::uint8_t>(c);
  for (std::size_t i = 0; i < kMarkerCrcDigits; ++i, crc <<= 4) {
    text[n++] = static_cast<std::uint8_t>(kHexDigits[crc >> 28]);
  }
  text[n++] = '\n';
  last_errno_ = replace_file(kMarkerName, kMarkerTempName, std::span(text.data(), n));
  if (last_errno_ == 0) {
    order_[0] = newest;
    order_[1] = previous;
    order_damaged_ = false;
  } else {
    // After a failure the marker on disk is the old one or, if only the directory fsync failed,
    // the new one: believe the disk.
    read_marker();
  }
  return last_errno_ == 0;
}

std::size_t FilePolicyStore::read_safety_record(std::span<std::uint8_t> out) const {
  return read_file(kSafetyName, out);
}

bool FilePolicyStore::write_safety_record(std::span<const std::uint8_t> bytes) {
  return write_record(kSafetyName, kSafetyTempName, bytes, kSafetyRecordMaxBytes);
}

std::size_t FilePolicyStore::read_key_record(std::span<std::uint8_t> out) const {
  return read_file(kKeyName, out);
}

bool FilePolicyStore::write_key_record(std::span<const std::uint8_t> bytes) {
  return write_record(kKeyName, kKeyTempName, bytes, kKeyRecordMaxBytes);
}

bool FilePolicyStore::write_record(const char* name, const char* tmp_name,
                                   std::span<const std::uint8_t> bytes, std::size_t max_bytes) {
  last_errno_ = bytes.size() > max_bytes ? EFBIG : replace_file(name, tmp_name, bytes);
  return last_errno_ == 0;
}

int FilePolicyStore::replace_file(const char* name, const char* tmp_name,
                                  std::span<const std::uint8_t> bytes) {
  const int fd = ops_.openat(dir_fd_, tmp_name, O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0) return errno;
  int err = write_all(ops_, fd, bytes);
  if (err == 0 && ops_.fsync(fd) != 0) err = errno;
  if (ops_.close(fd) != 0 && err == 0) err = errno;
  if (err == 0 && ops_.renameat(dir_fd_, tmp_name, name) != 0) err = errno;
  if (err != 0) {
    // Only the temp file goes: the file it was to replace is untouched.
    ops_.unlinkat(dir_fd_, tmp_name);
    return err;
  }
  // The rename is durable only once the directory entry is on disk.
  return ops_.fsync(dir_fd_) == 0 ? 0 : errno;
}

}  // namespace sb::hal
