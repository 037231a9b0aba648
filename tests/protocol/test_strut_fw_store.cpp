// strut-fw's store and trust as the process composes them (BoardStore, trust_robot_key,
// report_pool), on real directories, the libsodium verifier and the robot key compiled into this
// build (the build-time test key unless SUPERBALL_ROBOT_PUBLIC_KEY names another): a store that
// cannot be opened is one line and the built-in pool with the fault, never an exit; a bad,
// unsigned or foreign slot falls back with the fault; a pool signed by the test key, or by a key
// rotated in by it, runs.
#include <gtest/gtest.h>
#include <stdio.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "firmware/app/board_store.hpp"
#include "firmware/app/strut_fw.hpp"
#include "hal/linux/sodium_signature_verifier.hpp"
#include "policies/generated_key.hpp"
#include "policies/generated_pool.hpp"
#include "policies/pool_signing.hpp"
#include "tests/hal/crash_disk.hpp"
#include "tests/hal/temp_dir.hpp"
#include "tests/unit/firmware_fakes.hpp"

namespace sb::fw::app {
namespace {

namespace fs = std::filesystem;
using sb::test::TempDir;

// What a stdio stream received, for the one-line messages.
class CapturedLog {
 public:
  CapturedLog() : file_(std::tmpfile()) {}
  ~CapturedLog() {
    if (file_ != nullptr) std::fclose(file_);
  }
  std::FILE* get() { return file_; }
  std::string text() {
    std::fflush(file_);
    std::rewind(file_);
    std::string out;
    for (int c; (c = std::fgetc(file_)) != EOF;) out += static_cast<char>(c);
    return out;
  }

 private:
  std::FILE* file_;
};

// One board on fakes, except for the store and the trust, which are strut-fw's.
struct Board {
  explicit Board(hal::PolicyStore& store)
      : drives{fw::test::FakeDrive{clock}, fw::test::FakeDrive{clock}, fw::test::FakeDrive{clock},
               fw::test::FakeDrive{clock}},
        node(0,
             StrutHardware{can,
                           clock,
                           {&drives[0], &drives[1], &drives[2], &drives[3]},
                           {&endcaps[0], &endcaps[1]},
                           store},
             policies::kBuiltinPool) {
    trust_robot_key(node, verifier);
    node.init();
    clock.advance_us(10'000);
    node.step();
  }
  const StrutTelemetry& t() const { return node.telemetry(); }

  hal::SodiumSignatureVerifier verifier;
  fw::test::FakeCanPort can;
  fw::test::FakeClock clock;
  std::array<fw::test::FakeDrive, 4> drives;
  std::array<fw::test::FakeEndcap, 2> endcaps{};
  StrutNode node;
};

class StrutFwStore : public testing::Test {
 protected:
  void SetUp() override {
    const fs::path test_key = SB_TEST_KEY_DIR;
    if (policies::read_public_key(test_key) != policies::kRobotPublicKey) {
      GTEST_SKIP() << "this build trusts " << policies::kRobotPublicKeySource
                   << ", not its test key: the signed cases need the key's secret";
    }
    robot = policies::read_key_pair(test_key);
    file = policies::read_pool_file(SB_DEFAULT_POOL_FILE);
    file.pool = make_pool(77, file.pool.targets_m);  // not the built-in version
  }
  std::vector<std::uint8_t> signed_by(const policies::KeyPair& key) {
    policies::PoolFile f = file;
    policies::sign_pool_file(f, key);
    return policies::pool_record_bytes(f);
  }
  // Slot 0 holds `record` and is active, as an upload and activation leave it.
  void install(const std::vector<std::uint8_t>& record) {
    auto opened = hal::FilePolicyStore::open(dir.path().c_str());
    ASSERT_TRUE(opened.store) << opened.error.message();
    ASSERT_TRUE(opened.store->write(0, record));
    ASSERT_TRUE(opened.store->activate(0));
  }

  TempDir dir;
  policies::KeyPair robot;
  policies::PoolFile file;
};

TEST(StrutFwStoreOpen, AStoreThatCannotBeOpenedIsOneLineTheBuiltInPoolWithTheFaultAndStopped) {
  TempDir dir;
  std::ofstream(dir.file("plain")) << "x";
  for (const std::string& path : {dir.file("missing").string(), dir.file("plain").string()}) {
    CapturedLog log;
    BoardStore store(path.c_str(), false, log.get());
    EXPECT_FALSE(store.store().available());
    const std::string line = log.text();
    EXPECT_EQ(std::count(line.begin(), line.end(), '\n'), 1) << line;
    EXPECT_NE(line.find(path), std::string::npos) << line;
    EXPECT_NE(line.find("running the built-in pool"), std::string::npos) << line;
    Board b(store.store());
    EXPECT_EQ(b.t().pool_source, PoolSource::kBuiltIn);
    EXPECT_EQ(b.t().pool_error, PoolError::kStoreUnavailable);
    EXPECT_TRUE(b.t().fault_word & kFaultPoolInvalid);
    EXPECT_EQ(b.t().pool_version, policies::kBuiltinPool.version);
    EXPECT_EQ(b.t().cycle_count, 1u) << "it runs";
    EXPECT_TRUE(b.t().estop_latched) << "it cannot keep an e-stop, so it stays stopped";
    EXPECT_EQ(b.t().safety_boot_state, SafetyState::kStoreUnavailable);
  }
  CapturedLog log;
  BoardStore none(nullptr, false, log.get());
  EXPECT_TRUE(none.store().available()) << "no --store: no pool fault";
  Board b(none.store());
  EXPECT_EQ(b.t().fault_word & kFaultPoolInvalid, 0);
  EXPECT_TRUE(b.t().estop_latched) << "but no safety record: stopped";
  EXPECT_EQ(log.text(), "");
  BoardStore bench(nullptr, true, log.get());
  Board v(bench.store());
  EXPECT_FALSE(v.t().estop_latched) << "--volatile-safety: the record in RAM";
}

TEST_F(StrutFwStore, APoolSignedByTheRobotKeyRuns) {
  install(signed_by(robot));
  CapturedLog log;
  BoardStore store(dir.path().c_str(), false, log.get());
  Board b(store.store());
  EXPECT_EQ(b.t().pool_source, PoolSource::kStore);
  EXPECT_EQ(b.t().pool_error, PoolError::kOk);
  EXPECT_EQ(b.t().pool_version, 77u);
  EXPECT_EQ(b.t().fault_word & kFaultPoolInvalid, 0);
  report_pool(b.t(), log.get());
  EXPECT_EQ(log.text(), "");
}

TEST_F(StrutFwStore, UnsignedForeignOrCorruptSlotsFallBackWithTheFaultAndOneLine) {
  const policies::KeyPair stranger = policies::generate_key_pair(dir.file("stranger"));
  std::vector<std::uint8_t> corrupt = signed_by(robot);
  corrupt[fw::kPoolTargetsOffset + 5] ^= 0x20;
  struct Case {
    std::vector<std::uint8_t> record;
    PoolError error;
    const char* says;
  };
  for (const Case& c : {Case{policies::pool_record_bytes(file), PoolError::kUnsigned, "unsigned"},
                        Case{signed_by(stranger), PoolError::kUnknownSigner, "untrusted key"},
                        Case{corrupt, PoolError::kBadCrc, "bad CRC"}}) {
    TempDir store_dir;
    {
      auto opened = hal::FilePolicyStore::open(store_dir.path().c_str());
      ASSERT_TRUE(opened.store);
      ASSERT_TRUE(opened.store->write(1, c.record));
      ASSERT_TRUE(opened.store->activate(1));
    }
    CapturedLog log;
    BoardStore store(store_dir.path().c_str(), false, log.get());
    Board b(store.store());
    EXPECT_EQ(b.t().pool_source, PoolSource::kBuiltIn) << c.says;
    EXPECT_EQ(b.t().pool_error, c.error) << c.says;
    EXPECT_TRUE(b.t().fault_word & kFaultPoolInvalid) << c.says;
    EXPECT_EQ(b.t().pool_version, policies::kBuiltinPool.version);
    report_pool(b.t(), log.get());
    const std::string line = log.text();
    EXPECT_NE(line.find(c.says), std::string::npos) << line;
    EXPECT_NE(line.find("running the built-in pool"), std::string::npos) << line;
  }
}

TEST_F(StrutFwStore, APoolSignedByARotatedInKeyRunsOnceTheKeyRecordIsStored) {
  const policies::KeyPair second = policies::generate_key_pair(dir.file("second"));
  install(signed_by(second));
  {
    BoardStore store(dir.path().c_str(), false, stderr);
    Board b(store.store());
    EXPECT_EQ(b.t().pool_error, PoolError::kUnknownSigner);
    // What the upload will do with a key record: the board's check, then the store's write.
    PoolTrust trust = b.node.pool_trust();
    EXPECT_EQ(store_key_record(store.store(),
                               policies::make_key_record(second.public_key, 1, robot), trust),
              PoolError::kOk);
  }
  BoardStore store(dir.path().c_str(), false, stderr);
  Board b(store.store());
  EXPECT_EQ(b.t().pool_source, PoolSource::kStore);
  EXPECT_EQ(b.t().pool_error, PoolError::kOk);
  EXPECT_EQ(b.t().pool_version, 77u);
}

// An upload (check, write the inactive slot, activate) cut by a power failure at every byte and
// every metadata step, the page cache lost: the board that boots afterwards runs the old pool or
// the new one, verified, never anything else, and reports no fault.
TEST_F(StrutFwStore, APowerCutAtEveryByteOfAnUploadBootsTheOldOrTheNewPool) {
  file.pool = make_pool(1, file.pool.targets_m);
  const std::vector<std::uint8_t> old_record = signed_by(robot);
  file.pool = make_pool(2, file.pool.targets_m);
  const std::vector<std::uint8_t> new_record = signed_by(robot);
  sb::test::CrashDisk base;
  {
    auto s = hal::FilePolicyStore::open("disk", base);
    ASSERT_TRUE(s.store);
    ASSERT_TRUE(s.store->write(0, old_record) && s.store->activate(0));
  }
  base.power_cycle();
  auto upload = [&](sb::test::CrashDisk& disk, long cut) {
    auto s = hal::FilePolicyStore::open("disk", disk);
    ASSERT_TRUE(s.store);
    disk.arm(cut);
    Board b(*s.store);  // the running board that receives the upload
    const int slot = inactive_slot(*s.store);
    if (store_pool_record(*s.store, slot, new_record, RestLengthLimits{}, b.node.pool_trust()) ==
        PoolError::kOk) {
      s.store->activate(slot);
    }
  };
  sb::test::CrashDisk probe = base;
  upload(probe, -1);
  const long total = probe.units_used();
  ASSERT_GT(total, static_cast<long>(fw::kPoolRecordBytes));
  int saw_old = 0, saw_new = 0;
  for (long cut = 0; cut <= total; ++cut) {
    sb::test::CrashDisk disk = base;
    upload(disk, cut);
    disk.power_cycle();
    auto s = hal::FilePolicyStore::open("disk", disk);
    ASSERT_TRUE(s.store);
    Board b(*s.store);
    EXPECT_EQ(b.t().pool_source, PoolSource::kStore) << "cut at " << cut;
    EXPECT_EQ(b.t().pool_error, PoolError::kOk) << "cut at " << cut;
    EXPECT_EQ(b.t().fault_word & kFaultPoolInvalid, 0) << "cut at " << cut;
    const std::uint32_t v = b.t().pool_version;
    EXPECT_TRUE(v == 1 || v == 2) << "cut at " << cut << ": version " << v;
    saw_old += v == 1;
    saw_new += v == 2;
  }
  EXPECT_GT(saw_old, static_cast<int>(fw::kPoolRecordBytes));
  EXPECT_GE(saw_new, 1);
}

}  // namespace
}  // namespace sb::fw::app
