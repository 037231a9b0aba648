// The file-backed A/B policy store: round trips, persistence, refusals, and crash safety (a
// writer killed at random points never leaves a torn slot or marker).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cstdint>
#include <fstream>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "hal/linux/file_policy_store.hpp"
#include "tests/hal/allocation_counter.hpp"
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
  ASSERT_TRUE(store->write(0, bytes(7, 0x07)));  // shorter content replaces, not overlays
  EXPECT_EQ(read_slot(*store, 0), bytes(7, 0x07));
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

TEST(FilePolicyStore, CorruptOrUnreadableMarkerMeansNoActiveSlot) {
  for (const std::string content : {"", "2\n", "01", "0\n\n", "x", "\x01", "1 \n"}) {
    TempDir dir;
    put_file(dir.file("active"), content);
    auto store = open_store(dir);
    ASSERT_TRUE(store);
    EXPECT_EQ(store->active_slot(), -1) << "marker '" << content << "'";
  }
  TempDir dir;
  std::filesystem::create_directory(dir.file("active"));  // open() works, read() fails
  auto store = open_store(dir);
  ASSERT_TRUE(store);
  EXPECT_EQ(store->active_slot(), -1);
  for (const std::string content : {"0", "1\n"}) {
    TempDir ok_dir;
    put_file(ok_dir.file("active"), content);
    auto ok_store = open_store(ok_dir);
    ASSERT_TRUE(ok_store);
    EXPECT_EQ(ok_store->active_slot(), content[0] - '0');
  }
}

TEST(FilePolicyStore, StorageFailureReturnsFalseAndEmptiesTheSlot) {
  TempDir dir;
  auto store = open_store(dir);
  ASSERT_TRUE(store);
  ASSERT_TRUE(store->write(1, bytes(30, 0x30)));
  // A directory where the temp file must go makes creating it fail (even for root).
  std::filesystem::create_directory(dir.file("slot1.bin.tmp"));
  EXPECT_FALSE(store->write(1, bytes(31, 0x31)));
  EXPECT_EQ(store->last_errno(), EISDIR);
  EXPECT_TRUE(read_slot(*store, 1).empty());
  std::filesystem::create_directory(dir.file("active.tmp"));
  ASSERT_TRUE(store->activate(0) == false);
  EXPECT_EQ(store->active_slot(), -1);  // what the disk says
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

// A child process rewrites slot 0 and the marker as fast as it can and is SIGKILLed at a random
// moment inside a write; whatever it was doing, the next open sees one whole version of each file.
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
        result.store->write(0, (i % 2) ? large : small);
        result.store->activate(i % 2);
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
    const auto got = read_slot(*store, 0);
    EXPECT_TRUE(got == small || got == large)
        << "round " << round << ": " << got.size() << " bytes";
    saw_small += got == small;
    saw_large += got == large;
    EXPECT_TRUE(store->active_slot() == 0 || store->active_slot() == 1)
        << "round " << round << ": active " << store->active_slot();
  }
  EXPECT_EQ(killed, 40);
  // Both versions turned up, so the kills really landed at different points of the cycle.
  EXPECT_GT(saw_small, 0);
  EXPECT_GT(saw_large, 0);
}

}  // namespace
}  // namespace sb::hal
