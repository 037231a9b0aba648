// libFuzzer target: the policy store's activation marker (hal/linux/file_policy_store.hpp) as
// read at open() from any bytes on an in-memory disk. The first byte picks raw bytes or an order
// text given its right checksum, so the fuzzer gets past the CRC. Properties: no crash; the order
// read is one a store can hold; a damaged marker means nothing active; a marker taken as valid is
// byte for byte what a store writes for that order; a write repairs a damaged marker.
#include <fcntl.h>

#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "hal/crc32.hpp"
#include "hal/linux/file_policy_store.hpp"
#include "tests/fuzz/fuzz_input.hpp"
#include "tests/hal/crash_disk.hpp"

namespace {

using namespace sb;
using fuzz::check;

void put(test::CrashDisk& disk, const char* name, const std::vector<std::uint8_t>& bytes) {
  const int fd = disk.openat(0, name, O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0) fuzz::fail("the disk refused a file");
  if (!bytes.empty()) disk.write(fd, bytes.data(), bytes.size());
  disk.fsync(fd);
  disk.close(fd);
}

// What a store writes for the order (newest, previous).
std::vector<std::uint8_t> written_for(int newest, int previous) {
  test::CrashDisk disk;
  disk.arm(-1);
  auto opened = hal::FilePolicyStore::open("/store", disk);
  if (!opened.store) fuzz::fail("a fresh store did not open");
  if (newest < 0) {
    opened.store->activate_builtin();
  } else {
    if (previous >= 0) opened.store->activate(previous);
    opened.store->activate(newest);
  }
  return disk.contents("active");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  std::vector<std::uint8_t> marker(data + 1, data + size);
  if ((data[0] & 1) != 0) {
    char crc[9];
    std::snprintf(crc, sizeof crc, "%08x", crc32(marker));
    const std::string tail = std::string(" crc32=") + crc + "\n";
    marker.insert(marker.end(), tail.begin(), tail.end());
  }
  test::CrashDisk disk;
  disk.arm(-1);
  put(disk, "active", marker);
  auto opened = hal::FilePolicyStore::open("/store", disk);
  check(opened.store != nullptr, "the store did not open");
  hal::FilePolicyStore& store = *opened.store;
  const int newest = store.active_slot();
  const int previous = store.previous_slot();
  check(newest >= -1 && newest < hal::kPolicySlots, "active slot out of range");
  check(previous >= -1 && previous < hal::kPolicySlots, "previous slot out of range");
  check(previous < 0 || (newest >= 0 && previous != newest), "an order no store holds");
  if (store.order_damaged()) {
    check(newest < 0 && previous < 0, "a damaged marker left a slot active");
    check(store.activate(1), "activation on a damaged marker failed");
    check(!store.order_damaged() && store.active_slot() == 1, "a write did not repair it");
  } else {
    check(marker == written_for(newest, previous), "a marker no store writes was taken");
  }
  return 0;
}
