// The file-backed A/B policy store: round trips, persistence, the activation order, refusals, and
// crash safety: a writer killed at random points, and a power cut (page cache lost) at every byte
// of an upload, never leave a torn slot or marker, nor new content as the fallback.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "hal/crc32.hpp"
#include "hal/linux/file_policy_store.hpp"
#include "tests/hal/allocation_counter.hpp"
#include "tests/hal/crash_disk.hpp"
#include "tests/hal/temp_dir.hpp"

namespace sb::hal {
namespace {

using test::TempDir;

std::vector<std::uint8_t> bytes(std::size_t n, std::uint8_t value) {
  return std::vector<std::uint8_t>(n, value);
}

std::vector<std::uint8_t> read_slot(const PolicyStore& store, int slot) {
  std::array<std::uint8_t, kPolicySlotBytes> buffer{};
  const std::size_t n = store.read(slot, buffer);
  return {buffer.begin(), buffer.begin() + static_cast<std::ptrdiff_t>(std::min(n, buffer.size()))};
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void put_file(const std::string& path, const std::string& content) {
  std::ofstream(path, std::ios::binary) << content;
}

std::unique_ptr<FilePolicyStore> open_store(const TempDir& dir) {
  auto result = FilePolicyStore::open(dir.path().c_str());
  EXPECT_TRUE(result.store) << result.error.message();
  return std::move(result.store);
}

TEST(FilePolicyStore, MissingDirectoryIsAClearError) {
  TempDir dir;
  const std::string missing = dir.file("no-such-dir");
  auto result = FilePolicyStore::open(missing.c_str());
  EXPECT_FALSE(result.store);
  EXPECT_EQ(result.error.errno_value, ENOENT);
  EXPECT_EQ(std::string(result.error.message()),
            "policy store directory '" + missing + "' does not exist");
}

TEST(FilePolicyStore, PathThatIsAFileIsAClearError) {
  TempDir dir;
  put_file(dir.file("plain"), "x");
  auto result = FilePolicyStore::open(dir.file("plain").c_str());
  EXPECT_FALSE(result.store);
  EXPECT_NE(std::string(result.error.message()).find("is not a directory"), std::string::npos)
      << result.error.message();
}

TEST(FilePolicyStore, FreshStoreIsEmptyAndInactive) {
  TempDir dir;
  auto store = open_store(dir);
  ASSERT_TRUE(store);
  EXPECT_EQ(store->active_slot(), -1);
  EXPECT_TRUE(read_slot(*store, 0).empty());
  EXPECT_TRUE(read_slot(*store, 1).empty());
}

TEST(FilePolicyStore, WriteReadActivate) {
  TempDir dir;
  auto store = open_store(dir);
  ASSERT_TRUE(store);
  ASSERT_TRUE(store->write(0, bytes(48, 0xA0)));
  ASSERT_TRUE(store->write(1, bytes(kPolicySlotBytes, 0xB1)));  // a full slot fits
  EXPECT_EQ(read_slot(*store, 0), bytes(48, 0xA0));
  EXPECT_EQ(read_slot(*store, 1), bytes(kPolicySlotBytes, 0xB1));
  ASSERT_TRUE(store->activate(1));
  EXPECT_EQ(store->active_slot(), 1);
  ASSERT_TRUE(store->activate(0));
  EXPECT_EQ(store->active_slot(), 0);
  ASSERT_TRUE(store->write(1, bytes(7, 0x07)));  // shorter content replaces, not overlays
  EXPECT_EQ(read_slot(*store, 1), bytes(7, 0x07));
}

TEST(FilePolicyStore, ContentAndActiveSlotPersistAcrossInstances) {
  TempDir dir;
  {
    auto store = open_store(dir);
    ASSERT_TRUE(store);
    ASSERT_TRUE(store->write(1, bytes(100, 0x5A)));
    ASSERT_TRUE(store->activate(1));
  }
  auto again = open_store(dir);
  ASSERT_TRUE(again);
  EXPECT_EQ(again->active_slot(), 1);
  EXPECT_EQ(read_slot(*again, 1), bytes(100, 0x5A));
  EXPECT_TRUE(read_slot(*again, 0).empty());
}

TEST(FilePolicyStore, OversizeIsRefusedAndTheOldContentKept) {
  TempDir dir;
  auto store = open_store(dir);
  ASSERT_TRUE(store);
  ASSERT_TRUE(store->write(0, bytes(10, 0x11)));
  EXPECT_FALSE(store->write(0, bytes(kPolicySlotBytes + 1, 0x22)));
  EXPECT_EQ(store->last_errno(), EFBIG);
  EXPECT_EQ(read_slot(*store, 0), bytes(10, 0x11));
}

TEST(FilePolicyStore, BadSlotNumbersAreRefused) {
  TempDir dir;
  auto store = open_store(dir);
  ASSERT_TRUE(store);
  std::array<std::uint8_t, 4> out{};
  EXPECT_FALSE(store->write(2, bytes(1, 1)));
  EXPECT_FALSE(store->write(-1, bytes(1, 1)));
  EXPECT_FALSE(store->activate(2));
  EXPECT_EQ(store->read(5, out), 0u);
  EXPECT_EQ(store->active_slot(), -1);
}

TEST(FilePolicyStore, SmallOutBufferGetsAPrefixAndTheStoredSize) {
  TempDir dir;
  auto store = open_store(dir);
  ASSERT_TRUE(store);
  ASSERT_TRUE(store->write(0, bytes(20, 0x33)));
  std::array<std::uint8_t, 8> out{};
  EXPECT_EQ(store->read(0, out), 20u);
  EXPECT_EQ(out[7], 0x33);
}

TEST(FilePolicyStore, OversizeFileOnDiskReadsAsEmpty) {
  TempDir dir;
  put_file(dir.file("slot0.bin"), std::string(kPolicySlotBytes + 1, 'x'));
  auto store = open_store(dir);
  ASSERT_TRUE(store);
  EXPECT_TRUE(read_slot(*store, 0).empty());
}

TEST(FilePolicyStore, TornTempFilesAreIgnoredAndRemoved) {
  TempDir dir;
  {
    auto store = open_store(dir);
    ASSERT_TRUE(store);
    ASSERT_TRUE(store->write(0, bytes(64, 0x42)));
    ASSERT_TRUE(store->activate(0));
  }
  // What a crash between "write temp" and "rename" leaves behind.
  put_file(dir.file("slot0.bin.tmp"), "torn");
  put_file(dir.file("slot1.bin.tmp"), std::string(3, '\0'));
  put_file(dir.file("active.tmp"), "1");
  auto store = open_store(dir);
  ASSERT_TRUE(store);
  EXPECT_EQ(read_slot(*store, 0), bytes(64, 0x42));
  EXPECT_TRUE(read_slot(*store, 1).empty());
  EXPECT_EQ(store->active_slot(), 0);
  EXPECT_FALSE(std::filesystem::exists(dir.file("slot0.bin.tmp")));
  EXPECT_FALSE(std::filesystem::exists(dir.file("active.tmp")));
}

// The marker as the store writes it: the order's text, " crc32=" and its CRC-32 in hex.
std::string marker(const std::string& order) {
  char crc[9];
  std::snprintf(
      crc, sizeof crc, "%08x",
      sb::crc32(std::span(reinterpret_cast<const std::uint8_t*>(order.data()), order.size())));
  return order + " crc32=" + crc + "\n";
}

TEST(FilePolicyStore, AMarkerThatDoesNotCheckIsDamagedAndNothingIsActive) {
  const std::string kOrders[] = {"0", "1", "1 0", "0 1", "-"};
  for (const std::string& order : kOrders) {
    TempDir dir;
    put_file(dir.file("active"), marker(order));
    auto store = open_store(dir);
    ASSERT_TRUE(store);
    EXPECT_FALSE(store->order_damaged()) << order;
    EXPECT_EQ(store->active_slot(), order == "-" ? -1 : order[0] - '0') << order;
    EXPECT_EQ(store->previous_slot(), order.size() == 3 ? order[2] - '0' : -1) << order;
  }
  // Every byte of a valid marker changed, one at a time; old markers without a checksum; orders
  // that are no order even with a good checksum; an empty file, one that cannot be read.
  std::vector<std::string> damaged;
  const std::string good = marker("1 0");
  for (std::size_t i = 0; i < good.size(); ++i) {
    for (const int flip : {0x01, 0x20, 0x80}) {
      std::string m = good;
      m[i] = static_cast<char>(m[i] ^ flip);
      damaged.push_back(m);
    }
  }
  for (const char* old : {"0\n", "1 0\n", "\n", "1 0 crc32=\n"}) damaged.emplace_back(old);
  for (const char* order : {"0 0", "1 2", "1  0", "2", "", "01"}) damaged.push_back(marker(order));
  damaged.push_back(good + "x");
  damaged.push_back(good.substr(0, good.size() - 1));
  damaged.emplace_back("");
  for (const std::string& content : damaged) {
    TempDir dir;
    put_file(dir.file("active"), content);
    auto store = open_store(dir);
    ASSERT_TRUE(store);
    EXPECT_TRUE(store->order_damaged()) << "marker '" << content << "'";
    EXPECT_EQ(store->active_slot(), -1) << "marker '" << content << "'";
    EXPECT_EQ(store->previous_slot(), -1) << "marker '" << content << "'";
  }
  TempDir dir;
  std::filesystem::create_directory(dir.file("active"));  // open() works, read() fails
  auto store = open_store(dir);
  ASSERT_TRUE(store);
  EXPECT_EQ(store->active_slot(), -1);
  EXPECT_TRUE(store->order_damaged());
  // No marker at all: nothing was ever activated, which is no damage.
  TempDir fresh;
  EXPECT_FALSE(open_store(fresh)->order_damaged());
}

TEST(FilePolicyStore, TheMarkerWrittenIsTheOrderWithItsChecksumAndRepairsADamagedOne) {
  TempDir dir;
  put_file(dir.file("active"), "1 0\n");  // a marker of the format before the checksum
  auto store = open_store(dir);
  ASSERT_TRUE(store);
  ASSERT_TRUE(store->order_damaged());
  ASSERT_TRUE(store->write(0, bytes(10, 1)));
  ASSERT_TRUE(store->activate(0));
  EXPECT_FALSE(store->order_damaged());
  EXPECT_EQ(read_file(dir.file("active")), marker("0"));
  ASSERT_TRUE(store->write(1, bytes(10, 2)));
  ASSERT_TRUE(store->activate(1));
  EXPECT_EQ(read_file(dir.file("active")), marker("1 0"));
  ASSERT_TRUE(store->activate_builtin());
  EXPECT_EQ(read_file(dir.file("active")), marker("-"));
}

TEST(FilePolicyStore, StorageFailureReturnsFalseAndKeepsTheOldSlot) {
  TempDir dir;
  auto store = open_store(dir);
  ASSERT_TRUE(store);
  ASSERT_TRUE(store->write(1, bytes(30, 0x30)));
  // A directory where the temp file must go makes creating it fail (even for root).
  std::filesystem::create_directory(dir.file("slot1.bin.tmp"));
  EXPECT_FALSE(store->write(1, bytes(31, 0x31)));
  EXPECT_EQ(store->last_errno(), EISDIR);
  EXPECT_EQ(read_slot(*store, 1), bytes(30, 0x30)) << "a failed write deletes nothing";
  std::filesystem::create_directory(dir.file("active.tmp"));
  ASSERT_TRUE(store->activate(0) == false);
  EXPECT_EQ(store->active_slot(), -1);  // what the disk says
}

TEST(FilePolicyStore, TheActiveSlotIsNeverWritten) {
  TempDir dir;
  auto store = open_store(dir);
  ASSERT_TRUE(store);
  ASSERT_TRUE(store->write(0, bytes(20, 0x20)));
  ASSERT_TRUE(store->activate(0));
  EXPECT_FALSE(store->write(0, bytes(21, 0x21)));
  EXPECT_EQ(store->last_errno(), EBUSY);
  EXPECT_EQ(read_slot(*store, 0), bytes(20, 0x20));
  EXPECT_TRUE(store->write(1, bytes(22, 0x22))) << "the inactive one is";
}

TEST(FilePolicyStore, ActivationOrderIsNewestFirstAndPersists) {
  TempDir dir;
  {
    auto store = open_store(dir);
    ASSERT_TRUE(store);
    ASSERT_TRUE(store->write(0, bytes(10, 0xA0)));
    ASSERT_TRUE(store->activate(0));
    EXPECT_EQ(store->previous_slot(), -1);
    ASSERT_TRUE(store->write(1, bytes(10, 0xB1)));
    EXPECT_EQ(store->active_slot(), 0) << "writing does not activate";
    ASSERT_TRUE(store->activate(1));
    EXPECT_EQ(store->active_slot(), 1);
    EXPECT_EQ(store->previous_slot(), 0);
    ASSERT_TRUE(store->activate(1));  // again: nothing changes
    EXPECT_EQ(store->previous_slot(), 0);
  }
  {
    auto store = open_store(dir);
    ASSERT_TRUE(store);
    EXPECT_EQ(store->active_slot(), 1);
    EXPECT_EQ(store->previous_slot(), 0);
    // Rollback: the previous slot becomes active, and the other one its fallback.
    ASSERT_TRUE(store->activate(0));
    EXPECT_EQ(store->previous_slot(), 1);
    // Rewriting the fallback takes it out of the order: new content is never a fallback.
    ASSERT_TRUE(store->write(1, bytes(10, 0xC1)));
    EXPECT_EQ(store->active_slot(), 0);
    EXPECT_EQ(store->previous_slot(), -1);
  }
  {
    auto store = open_store(dir);
    ASSERT_TRUE(store);
    EXPECT_EQ(store->previous_slot(), -1);
    ASSERT_TRUE(store->activate_builtin());
    EXPECT_EQ(store->active_slot(), -1);
  }
  auto store = open_store(dir);
  ASSERT_TRUE(store);
  EXPECT_EQ(store->active_slot(), -1);
  EXPECT_EQ(read_slot(*store, 0), bytes(10, 0xA0)) << "rolling back to built-in deletes nothing";
}

TEST(FilePolicyStore, KeyRecordRoundTripsAndFailuresKeepTheOldOne) {
  TempDir dir;
  {
    auto store = open_store(dir);
    ASSERT_TRUE(store);
    std::array<std::uint8_t, 8> out{};
    EXPECT_EQ(store->read_key_record(out), 0u);
    ASSERT_TRUE(store->write_key_record(bytes(120, 0x4B)));
    EXPECT_FALSE(store->write_key_record(bytes(kKeyRecordMaxBytes + 1, 0x4C)));
    std::filesystem::create_directory(dir.file("key.bin.tmp"));
    EXPECT_FALSE(store->write_key_record(bytes(120, 0x4D)));
    std::filesystem::remove(dir.file("key.bin.tmp"));
  }
  auto store = open_store(dir);
  ASSERT_TRUE(store);
  std::array<std::uint8_t, kKeyRecordMaxBytes> out{};
  ASSERT_EQ(store->read_key_record(out), 120u);
  EXPECT_EQ(std::vector<std::uint8_t>(out.begin(), out.begin() + 120), bytes(120, 0x4B));
}

// A filesystem mounted read-only: what root meets too (a mode does not stop root).
class ReadOnlyFs final : public FileOps {
 public:
  int open_directory(const char* path) override { return real.open_directory(path); }
  int openat(int d, const char* n, int f, mode_t m) override { return real.openat(d, n, f, m); }
  ssize_t read(int fd, void* b, std::size_t n) override { return real.read(fd, b, n); }
  ssize_t write(int fd, const void* b, std::size_t n) override { return real.write(fd, b, n); }
  int fsync(int fd) override { return real.fsync(fd); }
  int close(int fd) override { return real.close(fd); }
  int renameat(int d, const char* a, const char* b) override { return real.renameat(d, a, b); }
  int unlinkat(int d, const char* n) override { return real.unlinkat(d, n); }
  int access_writable(int /*dir_fd*/) override {
    errno = EROFS;
    return -1;
  }
  FileOps& real = posix_file_ops();
};

TEST(FilePolicyStore, ReadOnlyDirectoryIsAClearError) {
  TempDir dir;
  ReadOnlyFs read_only;
  auto result = FilePolicyStore::open(dir.path().c_str(), read_only);
  EXPECT_FALSE(result.store);
  EXPECT_EQ(result.error.errno_value, EROFS);
  EXPECT_EQ(std::string(result.error.message()), "policy store directory '" + dir.path().string() +
                                                     "' is not writable: Read-only file system");
  if (geteuid() == 0) return;  // root writes through any mode; the rest needs a plain user
  std::filesystem::create_directory(dir.file("ro"));
  chmod(dir.file("ro").c_str(), 0555);
  auto mode = FilePolicyStore::open(dir.file("ro").c_str());
  EXPECT_FALSE(mode.store);
  EXPECT_EQ(mode.error.errno_value, EACCES);
  chmod(dir.file("ro").c_str(), 0755);
}

// ---- a power cut at every byte (test::CrashDisk) ------------------------------------------------

// The size of a signed pool record (firmware/control/pool.hpp); the store does not look inside.
constexpr std::size_t kRecordBytes = 232;

struct Outcome {
  int active = -1;
  int previous = -1;
  std::vector<std::uint8_t> slot0, slot1;
};

Outcome reboot(test::CrashDisk& disk, bool keep_unsynced_entries) {
  disk.power_cycle(keep_unsynced_entries);
  auto result = FilePolicyStore::open("disk", disk);
  EXPECT_TRUE(result.store) << result.error.message();
  if (!result.store) return {};
  return {result.store->active_slot(), result.store->previous_slot(), read_slot(*result.store, 0),
          read_slot(*result.store, 1)};
}

// `change` on a copy of `base` whose power fails after `cut` units (each byte, create, fsync,
// rename and unlink; -1: never), the store closed again: the disk as the change left it.
template <typename Change>
test::CrashDisk run_cut(const test::CrashDisk& base, long cut, Change change) {
  test::CrashDisk disk = base;
  {
    auto s = FilePolicyStore::open("disk", disk);
    EXPECT_TRUE(s.store);
    if (s.store) {
      disk.arm(cut);
      change(*s.store);
    }
  }
  return disk;
}

// How many units `change` uses: the cuts a crash test makes.
template <typename Change>
long units_used(const test::CrashDisk& base, Change change) {
  return run_cut(base, -1, change).units_used();
}

// Slot 0 = A active, then an upload of B into slot 1 and its activation, cut after every unit
// (each byte of both files, each create, fsync, rename and unlink) with the page cache lost.
TEST(FilePolicyStoreCrash, UploadCutAtEveryByteLeavesTheOldOrTheNewPool) {
  const auto a = bytes(kRecordBytes, 0xA5);
  const auto b = bytes(kRecordBytes, 0xB6);
  auto upload = [&](FilePolicyStore& s) {
    if (s.write(1, b)) s.activate(1);
  };
  test::CrashDisk base;
  {
    auto s = FilePolicyStore::open("disk", base);
    ASSERT_TRUE(s.store);
    ASSERT_TRUE(s.store->write(0, a) && s.store->activate(0));
  }
  base.power_cycle();
  const long total = units_used(base, upload);
  ASSERT_GT(total, static_cast<long>(kRecordBytes));
  for (const bool keep : {false, true}) {
    int saw_old = 0, saw_new = 0;
    for (long n = 0; n <= total; ++n) {
      test::CrashDisk disk = run_cut(base, n, upload);
      const Outcome o = reboot(disk, keep);
      const std::string at = "cut at unit " + std::to_string(n) + (keep ? " (entries kept)" : "");
      if (o.active == 0) {
        EXPECT_EQ(o.slot0, a) << at;
        EXPECT_EQ(o.previous, -1) << at;
        ++saw_old;
      } else {
        ASSERT_EQ(o.active, 1) << at;
        EXPECT_EQ(o.slot1, b) << at;
        EXPECT_EQ(o.previous, 0) << at;
        EXPECT_EQ(o.slot0, a) << at;
        ++saw_new;
      }
    }
    EXPECT_GT(saw_old, static_cast<int>(kRecordBytes)) << "every cut inside the slot write";
    EXPECT_GE(saw_new, 1) << "the uncut upload";
  }
}

std::vector<std::uint8_t> read_safety(const PolicyStore& store) {
  std::array<std::uint8_t, kSafetyRecordMaxBytes> buffer{};
  const std::size_t n = store.read_safety_record(buffer);
  return {buffer.begin(), buffer.begin() + static_cast<std::ptrdiff_t>(std::min(n, buffer.size()))};
}

// The safety record (the e-stop latch, firmware/safety/safety_record.hpp): kept across instances;
// a directory with none of the store's files is blank, one with any of them is not.
TEST(FilePolicyStore, SafetyRecordPersistsAndOnlyANewDirectoryIsBlank) {
  TempDir dir;
  {
    auto store = open_store(dir);
    ASSERT_TRUE(store);
    EXPECT_TRUE(store->blank());
    EXPECT_TRUE(read_safety(*store).empty());
    ASSERT_TRUE(store->write_safety_record(bytes(12, 0x5A)));
    EXPECT_TRUE(store->blank()) << "as it was when opened";
    EXPECT_FALSE(store->write_safety_record(bytes(kSafetyRecordMaxBytes + 1, 1)));
    EXPECT_EQ(store->last_errno(), EFBIG);
  }
  {
    auto store = open_store(dir);
    ASSERT_TRUE(store);
    EXPECT_FALSE(store->blank());
    EXPECT_EQ(read_safety(*store), bytes(12, 0x5A));
  }
  // A store with history whose record is gone is not blank: the firmware calls that lost.
  for (const char* name : {"slot0.bin", "slot1.bin", "active", "key.bin", "counter", "safety"}) {
    TempDir other;
    put_file(other.file(name), "x");
    auto store = open_store(other);
    ASSERT_TRUE(store);
    EXPECT_FALSE(store->blank()) << name;
  }
}

// The latched record replaces the unlatched one, cut at every unit with the page cache lost: the
// store holds one of the two records, whole.
TEST(FilePolicyStoreCrash, SafetyRecordCutAtEveryByteIsTheOldOrTheNew) {
  const auto old_record = bytes(12, 0x11);
  const auto new_record = bytes(12, 0x22);
  test::CrashDisk base;
  {
    auto s = FilePolicyStore::open("disk", base);
    ASSERT_TRUE(s.store);
    ASSERT_TRUE(s.store->write_safety_record(old_record));
  }
  base.power_cycle();
  const long total =
      units_used(base, [&](FilePolicyStore& s) { EXPECT_TRUE(s.write_safety_record(new_record)); });
  int saw_old = 0, saw_new = 0;
  for (long n = 0; n <= total; ++n) {
    test::CrashDisk disk =
        run_cut(base, n, [&](FilePolicyStore& s) { s.write_safety_record(new_record); });
    disk.power_cycle(false);
    auto s = FilePolicyStore::open("disk", disk);
    ASSERT_TRUE(s.store);
    const auto got = read_safety(*s.store);
    if (got == old_record) {
      ++saw_old;
    } else {
      EXPECT_EQ(got, new_record) << "cut at unit " << n;
      ++saw_new;
    }
  }
  EXPECT_GE(saw_old, 12);
  EXPECT_GE(saw_new, 1);
}

// Slot 1 active over slot 0; rewriting slot 0 (the fallback) is cut at every unit. Slot 1 stays
// active and whole; slot 0 is the fallback only while it still holds exactly the old pool.
TEST(FilePolicyStoreCrash, RewritingTheFallbackCutAtEveryByteNeverMakesNewContentAFallback) {
  const auto a = bytes(kRecordBytes, 0xA5);
  const auto b = bytes(kRecordBytes, 0xB6);
  const auto c = bytes(kRecordBytes - 10, 0xC7);
  test::CrashDisk base;
  {
    auto s = FilePolicyStore::open("disk", base);
    ASSERT_TRUE(s.store);
    ASSERT_TRUE(s.store->write(0, a) && s.store->activate(0));
    ASSERT_TRUE(s.store->write(1, b) && s.store->activate(1));
  }
  base.power_cycle();
  const long total = units_used(base, [&](FilePolicyStore& s) { EXPECT_TRUE(s.write(0, c)); });
  for (const bool keep : {false, true}) {
    for (long n = 0; n <= total; ++n) {
      test::CrashDisk disk = run_cut(base, n, [&](FilePolicyStore& s) { s.write(0, c); });
      const Outcome o = reboot(disk, keep);
      const std::string at = "cut at unit " + std::to_string(n) + (keep ? " (entries kept)" : "");
      EXPECT_EQ(o.active, 1) << at;
      EXPECT_EQ(o.slot1, b) << at;
      if (o.previous == 0) {
        EXPECT_EQ(o.slot0, a) << at;
      }
      EXPECT_TRUE(o.slot0 == a || o.slot0 == c) << at << ": slot 0 torn, " << o.slot0.size();
    }
  }
}

std::vector<int>* g_escaped = nullptr;  // keeps the compiler from eliding the allocation

TEST(AllocationCounter, SeesMallocAndNew) {
  if (!test::kAllocationCounting) GTEST_SKIP() << "AddressSanitizer owns malloc here";
  long allocations = 0;
  {
    test::CountAllocations count;
    g_escaped = new std::vector<int>(10);
    allocations = count.stop();
  }
  delete g_escaped;
  EXPECT_EQ(allocations, 2);  // the vector object and its elements
}

TEST(FilePolicyStore, ReadWriteActivateDoNotAllocate) {
  if (!test::kAllocationCounting) GTEST_SKIP() << "AddressSanitizer owns malloc here";
  TempDir dir;
  auto store = open_store(dir);
  ASSERT_TRUE(store);
  std::array<std::uint8_t, kPolicySlotBytes> pool{};
  pool.fill(0x77);
  std::array<std::uint8_t, kPolicySlotBytes> back{};
  bool ok = false;
  std::size_t n = 0;
  long allocations = 0;
  {
    test::CountAllocations count;
    ok = store->write(1, pool) && store->activate(1) && store->active_slot() == 1;
    n = store->read(1, back);
    allocations = count.stop();
  }
  EXPECT_TRUE(ok);
  EXPECT_EQ(n, kPolicySlotBytes);
  EXPECT_EQ(back, pool);
  EXPECT_EQ(allocations, 0);
}

// A child process uploads into the inactive slot and activates it, alternating small and large
// content, as fast as it can, and is SIGKILLed at a random moment; whatever it was doing, the
// next open sees one whole version of each file, and the active slot holds a whole pool.
// The files a board's store holds have the same sizes on every target (32-bit armhf included):
// a whole pool record, a whole key record, and the order marker as text.
TEST(FilePolicyStore, FileSizesAreTheRecordsOnEveryTarget) {
  TempDir dir;
  auto store = open_store(dir);
  ASSERT_TRUE(store);
  ASSERT_TRUE(store->write(0, bytes(232, 0x11)));
  ASSERT_TRUE(store->write(1, bytes(kPolicySlotBytes, 0x22)));
  ASSERT_TRUE(store->activate(0));
  ASSERT_TRUE(store->activate(1));
  ASSERT_TRUE(store->write_key_record(bytes(120, 0x33)));
  const auto size_of = [&](const char* name) {
    struct stat st {};
    return ::stat(dir.file(name).c_str(), &st) == 0 ? static_cast<long long>(st.st_size) : -1LL;
  };
  EXPECT_EQ(size_of("slot0.bin"), 232);
  EXPECT_EQ(size_of("slot1.bin"), static_cast<long long>(kPolicySlotBytes));
  EXPECT_EQ(size_of("key.bin"), 120);
  EXPECT_EQ(size_of("active"), 19) << "\"1 0 crc32=xxxxxxxx\\n\"";
  // And they read back whole after a reopen.
  store.reset();
  store = open_store(dir);
  ASSERT_TRUE(store);
  EXPECT_EQ(read_slot(*store, 0), bytes(232, 0x11));
  EXPECT_EQ(read_slot(*store, 1).size(), kPolicySlotBytes);
  EXPECT_EQ(store->active_slot(), 1);
}

TEST(FilePolicyStore, KillMidWriteLeavesOldOrNewNeverTorn) {
  TempDir dir;
  const auto small = bytes(100, 0xAA);
  const auto large = bytes(kPolicySlotBytes, 0xBB);
  // One write+activate cycle on this disk (fsync makes it milliseconds on ext4, µs on tmpfs),
  // so the kill can be aimed anywhere inside a cycle.
  std::uint64_t cycle_us = 0;
  {
    auto store = open_store(dir);
    ASSERT_TRUE(store);
    const auto t0 = std::chrono::steady_clock::now();
    ASSERT_TRUE(store->write(0, small));
    ASSERT_TRUE(store->activate(0));
    ASSERT_TRUE(store->write(1, large));
    cycle_us = static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::microseconds>(
                                              std::chrono::steady_clock::now() - t0)
                                              .count()) +
               1;
  }
  std::mt19937_64 rng(1234);
  int killed = 0, saw_small = 0, saw_large = 0;
  for (int round = 0; round < 40; ++round) {
    int progress[2];
    ASSERT_EQ(pipe(progress), 0);
    const pid_t child = fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      close(progress[0]);
      auto result = FilePolicyStore::open(dir.path().c_str());
      if (!result.store) _exit(3);
      for (int i = 0;; ++i) {
        const int slot = 1 - result.store->active_slot();
        if (!result.store->write(slot, slot == 0 ? small : large)) _exit(5);
        if (!result.store->activate(slot)) _exit(6);
        if (::write(progress[1], "x", 1) != 1) _exit(4);
      }
    }
    close(progress[1]);
    char x = 0;
    ASSERT_EQ(::read(progress[0], &x, 1), 1) << "the writer never completed a cycle";
    std::this_thread::sleep_for(std::chrono::microseconds(rng() % (2 * cycle_us)));
    kill(child, SIGKILL);
    int status = 0;
    waitpid(child, &status, 0);
    close(progress[0]);
    if (WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) ++killed;

    auto store = open_store(dir);
    ASSERT_TRUE(store);
    const int active = store->active_slot();
    ASSERT_TRUE(active == 0 || active == 1) << "round " << round << ": active " << active;
    EXPECT_EQ(read_slot(*store, active), active == 0 ? small : large) << "round " << round;
    const auto other = read_slot(*store, 1 - active);
    EXPECT_TRUE(other == small || other == large)
        << "round " << round << ": " << other.size() << " bytes";
    saw_small += active == 0;
    saw_large += active == 1;
  }
  EXPECT_EQ(killed, 40);
  // Both slots turned up active, so the kills really landed at different points of the cycle.
  EXPECT_GT(saw_small, 0);
  EXPECT_GT(saw_large, 0);
}

}  // namespace
}  // namespace sb::hal
