// Which pools a board accepts (firmware/control/pool_trust.hpp), on the fake verifier: signed
// records by a trusted key pass, unsigned ones, other keys and any changed bit (even one resealed
// with a correct CRC) do not, before a write and again at boot; key rotation through a record
// signed by the robot key; the newest valid activated slot runs, else the built-in pool.
#include <gtest/gtest.h>

#include "firmware/control/pool_trust.hpp"
#include "hal/crc32.hpp"
#include "tests/unit/fake_verifier.hpp"
#include "tests/unit/last_status.hpp"

namespace sb::fw::test {
namespace {

const hal::PublicKey kRobot = fake_key(1);
const hal::PublicKey kSecond = fake_key(2);
const hal::PublicKey kStranger = fake_key(3);

void reseal(std::span<std::uint8_t> bytes, std::size_t crc_offset) {
  const std::uint32_t crc = crc32(bytes.first(crc_offset));
  for (std::size_t i = 0; i < 4; ++i)
    bytes[crc_offset + i] = static_cast<std::uint8_t>(crc >> (8 * i));
}

class PoolTrustTest : public testing::Test {
 protected:
  PoolTrustTest() {
    trust.verifier = &verifier;
    trust.robot_key = kRobot;
  }
  PoolError check(std::span<const std::uint8_t> bytes) {
    return check_pool_record(bytes, RestLengthLimits{}, trust);
  }

  FakeVerifier verifier;
  PoolTrust trust;
  Pool pool = make_pool(42, ramp_targets(0.70f, 0.004f));
};

TEST_F(PoolTrustTest, ARecordSignedByTheRobotKeyIsAccepted) {
  const auto record = fake_signed_record(pool, kRobot);
  PoolRecord out;
  ASSERT_EQ(check_pool_record(record, RestLengthLimits{}, trust, &out), PoolError::kOk);
  EXPECT_EQ(out.pool.version, 42u);
  EXPECT_EQ(out.pool.targets_m, pool.targets_m);
  EXPECT_EQ(out.signature.key_id, key_id_of(kRobot));
  EXPECT_STREQ(out.provenance.origin_kind.data(), "test");
}

TEST_F(PoolTrustTest, UnsignedOtherKeysAndNoVerifierAreRefused) {
  std::array<std::uint8_t, kPoolRecordBytes> unsigned_record{};
  serialize_pool(pool, unsigned_record);
  EXPECT_EQ(check(unsigned_record), PoolError::kUnsigned);
  EXPECT_EQ(check(fake_signed_record(pool, kStranger)), PoolError::kUnknownSigner);
  EXPECT_EQ(check(fake_signed_record(pool, kSecond)), PoolError::kUnknownSigner)
      << "the second key only counts once a key record introduced it";
  // The right key id over a signature made by another key.
  auto forged = fake_signed_record(pool, kStranger);
  for (std::size_t i = 0; i < kKeyIdBytes; ++i) forged[kPoolKeyIdOffset + i] = kRobot[i];
  reseal(forged, kPoolCrcOffset);
  EXPECT_EQ(check(forged), PoolError::kBadSignature);
  trust.verifier = nullptr;
  EXPECT_EQ(check(fake_signed_record(pool, kRobot)), PoolError::kBadSignature);
  // A record from before signatures: refused as unsigned, whatever it holds.
  auto v1 = fake_signed_record(pool, kRobot);
  v1[4] = 1;
  EXPECT_EQ(check(v1), PoolError::kUnsigned);
}

TEST_F(PoolTrustTest, ParsingIsStrict) {
  const auto good = fake_signed_record(pool, kRobot);
  std::array<std::uint8_t, kPoolRecordBytes + 1> longer{};
  std::copy(good.begin(), good.end(), longer.begin());
  EXPECT_EQ(check(longer), PoolError::kBadFormat) << "trailing bytes";
  EXPECT_EQ(check(std::span(good).first(kPoolRecordBytes - 1)), PoolError::kTruncated);
  for (const std::uint8_t c : {std::uint8_t{0x07}, std::uint8_t{0x80}}) {
    auto bad_kind = good;
    bad_kind[kPoolOriginKindOffset + 1] = c;  // not printable ASCII
    reseal(bad_kind, kPoolCrcOffset);
    EXPECT_EQ(check(bad_kind), PoolError::kBadFormat);
  }
  auto gap = good;
  gap[kPoolOriginKindOffset + 5] = 'x';  // text after the NUL padding began ("test\0x")
  reseal(gap, kPoolCrcOffset);
  EXPECT_EQ(check(gap), PoolError::kBadFormat);
  Pool content;
  content.version = 5;
  EXPECT_EQ(parse_pool(good, RestLengthLimits{}, content), PoolError::kOk);
  EXPECT_EQ(content.version, 42u) << "parse_pool judges content, not trust";
}

// The CRC stops an accident; the signature stops an edit that fixes the CRC.
TEST_F(PoolTrustTest, EveryResealedBitFlipInTheSignedBytesIsRefused) {
  const auto good = fake_signed_record(pool, kRobot);
  int refused_by_signature = 0;
  for (std::size_t bit = 0; bit < 8 * kPoolCrcOffset; ++bit) {
    auto bytes = good;
    bytes[bit / 8] ^= static_cast<std::uint8_t>(1u << (bit % 8));
    reseal(bytes, kPoolCrcOffset);
    const PoolError e = check(bytes);
    EXPECT_NE(e, PoolError::kOk) << "bit " << bit;
    refused_by_signature += e == PoolError::kBadSignature;
  }
  // Lengths, version and provenance: everything the parser itself has no rule against.
  EXPECT_GT(refused_by_signature, 8 * 96);
  auto bytes = good;
  bytes[kPoolTargetsOffset + 10] ^= 0x01;  // one length, 0.1 mm off, resealed
  reseal(bytes, kPoolCrcOffset);
  EXPECT_EQ(check(bytes), PoolError::kBadSignature);
}

TEST_F(PoolTrustTest, TheSecondKeyCountsAfterARotationSignedByTheRobotKey) {
  FakeStore store;
  const auto by_second = fake_signed_record(pool, kSecond);
  EXPECT_EQ(store_key_record(store, fake_key_record(kSecond, 1, kStranger), trust),
            PoolError::kUnknownSigner);
  EXPECT_EQ(store_key_record(store, fake_key_record(kSecond, 1, kSecond), trust),
            PoolError::kUnknownSigner)
      << "a key cannot introduce itself";
  auto forged = fake_key_record(kSecond, 1, kRobot);
  forged[kKeyRecordKeyOffset] ^= 0x80;  // another key under the robot key's signature
  reseal(forged, kKeyRecordCrcOffset);
  EXPECT_EQ(store_key_record(store, forged, trust), PoolError::kBadSignature);
  EXPECT_EQ(store.key_size, 0u) << "nothing refused is stored";
  EXPECT_EQ(check(by_second), PoolError::kUnknownSigner);

  ASSERT_EQ(store_key_record(store, fake_key_record(kSecond, 1, kRobot), trust), PoolError::kOk);
  EXPECT_EQ(check(by_second), PoolError::kOk);
  EXPECT_EQ(check(fake_signed_record(pool, kRobot)), PoolError::kOk) << "the robot key stays";
  EXPECT_EQ(store_key_record(store, fake_key_record(kStranger, 1, kRobot), trust),
            PoolError::kStaleKey)
      << "a replayed or older record does not replace the key";

  // After a reboot the key comes back from the store.
  PoolTrust rebooted;
  rebooted.verifier = &verifier;
  rebooted.robot_key = kRobot;
  EXPECT_EQ(load_rotated_key(store, rebooted), PoolError::kOk);
  EXPECT_EQ(check_pool_record(by_second, RestLengthLimits{}, rebooted), PoolError::kOk);
  store.key_record[kKeyRecordKeyOffset + 3] ^= 1;
  EXPECT_EQ(load_rotated_key(store, rebooted), PoolError::kBadCrc);
  EXPECT_EQ(check_pool_record(by_second, RestLengthLimits{}, rebooted), PoolError::kUnknownSigner);
}

TEST_F(PoolTrustTest, StorePoolRecordWritesOnlyAcceptedRecordsAndNeverTheActiveSlot) {
  FakeStore store;
  std::array<std::uint8_t, kPoolRecordBytes> unsigned_record{};
  serialize_pool(pool, unsigned_record);
  EXPECT_EQ(store_pool_record(store, 0, unsigned_record, RestLengthLimits{}, trust),
            PoolError::kUnsigned);
  EXPECT_EQ(store.sizes[0], 0u);
  const auto good = fake_signed_record(pool, kRobot);
  EXPECT_EQ(inactive_slot(store), 0);
  ASSERT_EQ(store_pool_record(store, 0, good, RestLengthLimits{}, trust), PoolError::kOk);
  ASSERT_TRUE(store.activate(0));
  EXPECT_EQ(inactive_slot(store), 1);
  EXPECT_EQ(store_pool_record(store, 0, good, RestLengthLimits{}, trust), PoolError::kActiveSlot);
  const Pool too_long = make_pool(43, ramp_targets(1.2f, 0.0f));
  EXPECT_EQ(
      store_pool_record(store, 1, fake_signed_record(too_long, kRobot), RestLengthLimits{}, trust),
      PoolError::kOutOfRange);
  EXPECT_EQ(store.sizes[1], 0u);
}

TEST_F(PoolTrustTest, BootRunsTheNewestValidActivatedSlot) {
  std::array<std::uint8_t, hal::kPolicySlotBytes> scratch{};
  FakeStore store;
  const RestLengthLimits limits{};
  EXPECT_EQ(select_boot_pool(store, limits, trust, scratch).error, PoolError::kNoActiveSlot);
  const Pool older = make_pool(1, ramp_targets(0.8f, 0.001f));
  const Pool newer = make_pool(2, ramp_targets(0.9f, 0.001f));
  ASSERT_EQ(store_pool_record(store, 0, fake_signed_record(older, kRobot), limits, trust),
            PoolError::kOk);
  store.activate(0);
  ASSERT_EQ(store_pool_record(store, 1, fake_signed_record(newer, kRobot), limits, trust),
            PoolError::kOk);
  BootPool boot = select_boot_pool(store, limits, trust, scratch);
  EXPECT_EQ(boot.slot, 0) << "written but not activated: never run";
  PoolRecord held;
  ASSERT_EQ(read_stored_pool(store, 1, limits, trust, scratch, held), PoolError::kOk);
  EXPECT_EQ(held.pool.version, 2u) << "what an activation compares with the version it is told";
  EXPECT_EQ(held.pool.crc32, newer.crc32);
  EXPECT_EQ(read_stored_pool(store, 2, limits, trust, scratch, held), PoolError::kEmpty);
  store.activate(1);
  boot = select_boot_pool(store, limits, trust, scratch);
  EXPECT_EQ(boot.slot, 1);
  EXPECT_EQ(boot.error, PoolError::kOk);
  EXPECT_EQ(boot.record.pool.version, 2u);
  // The newest slot turns bad (a flipped bit on the medium): the previous one runs, and the
  // board says why the newest did not.
  store.slots[1][kPoolTargetsOffset] ^= 0x04;
  boot = select_boot_pool(store, limits, trust, scratch);
  EXPECT_EQ(boot.slot, 0);
  EXPECT_EQ(boot.error, PoolError::kBadCrc);
  EXPECT_EQ(boot.record.pool.version, 1u);
  store.slots[0][kPoolTargetsOffset] ^= 0x04;
  boot = select_boot_pool(store, limits, trust, scratch);
  EXPECT_EQ(boot.slot, -1) << "neither: the built-in pool";
  EXPECT_EQ(boot.error, PoolError::kBadCrc);
  // An activation order the store cannot read back: no slot is guessed, whatever it holds.
  store.slots[0][kPoolTargetsOffset] ^= 0x04;
  store.damaged_order = true;
  boot = select_boot_pool(store, limits, trust, scratch);
  EXPECT_EQ(boot.slot, -1);
  EXPECT_EQ(boot.error, PoolError::kOrderDamaged);
  EXPECT_STREQ(to_string(boot.error), "activation order damaged");
}

TEST(StrutNodeBoot, AnUnsignedOrForeignStoredPoolFallsBackToTheBuiltInPoolWithTheFault) {
  const FakeVerifier verifier;
  const Pool stored = make_pool(9, ramp_targets(1.0f, -0.004f));
  std::array<std::uint8_t, kPoolRecordBytes> unsigned_record{};
  serialize_pool(stored, unsigned_record);
  struct Case {
    std::span<const std::uint8_t> record;
    PoolError error;
  };
  const auto foreign = fake_signed_record(stored, kStranger);
  const auto good = fake_signed_record(stored, kRobot);
  for (const Case& c : {Case{unsigned_record, PoolError::kUnsigned},
                        Case{foreign, PoolError::kUnknownSigner}, Case{good, PoolError::kOk}}) {
    StrutBench b(4);
    b.node.set_pool_trust(&verifier, kRobot);
    b.store.write(0, c.record);
    b.store.activate(0);
    b.node.init();
    const StrutTelemetry& t = b.node.telemetry();
    EXPECT_EQ(t.pool_error, c.error);
    b.cycle();
    if (c.error == PoolError::kOk) {
      EXPECT_EQ(t.pool_source, PoolSource::kStore);
      EXPECT_EQ(b.node.active_pool().version, 9u);
      EXPECT_EQ(t.fault_word & kFaultPoolInvalid, 0);
    } else {
      EXPECT_EQ(t.pool_source, PoolSource::kBuiltIn);
      EXPECT_EQ(b.node.active_pool().version, 7u) << "StrutBench's built-in pool";
      EXPECT_TRUE(t.fault_word & kFaultPoolInvalid);
      EXPECT_EQ(last_status(b).pool_version, 7);
    }
  }
}

TEST(StrutNodeBoot, WithoutTrustABoardRunsOnlyItsBuiltInPool) {
  StrutBench b(1);
  b.store.write(0, fake_signed_record(make_pool(9, ramp_targets(0.9f, 0.0f)), kRobot));
  b.store.activate(0);
  b.node.init();
  EXPECT_EQ(b.node.telemetry().pool_source, PoolSource::kBuiltIn);
  EXPECT_EQ(b.node.telemetry().pool_error, PoolError::kUnknownSigner) << "it trusts no key";
}

TEST(StrutNodeBoot, APoolByTheRotatedKeyRunsAndABadKeyRecordIsAFault) {
  const FakeVerifier verifier;
  const Pool stored = make_pool(11, ramp_targets(0.95f, -0.002f));
  {
    StrutBench b(5);
    b.node.set_pool_trust(&verifier, kRobot);
    const auto key = fake_key_record(kSecond, 3, kRobot);
    b.store.write_key_record(key);
    b.store.write(1, fake_signed_record(stored, kSecond));
    b.store.activate(1);
    b.node.init();
    EXPECT_EQ(b.node.telemetry().pool_source, PoolSource::kStore);
    EXPECT_EQ(b.node.active_pool().version, 11u);
    EXPECT_TRUE(b.node.pool_trust().has_rotated_key);
    EXPECT_EQ(b.node.pool_trust().rotated.serial, 3u);
  }
  {
    StrutBench b(5);
    b.node.set_pool_trust(&verifier, kRobot);
    b.store.write_key_record(fake_key_record(kSecond, 3, kStranger));
    b.node.init();
    b.cycle();
    EXPECT_EQ(b.node.telemetry().pool_error, PoolError::kUnknownSigner);
    EXPECT_TRUE(b.node.telemetry().fault_word & kFaultPoolInvalid);
    EXPECT_FALSE(b.node.pool_trust().has_rotated_key);
  }
}

TEST(StrutNodeBoot, AnUnavailableStoreIsAFaultNotAStop) {
  class Unavailable final : public FakeStore {
   public:
    bool available() const override { return false; }
  };
  const FakeVerifier verifier;
  Unavailable store;
  FakeCanPort can;
  FakeClock clock;
  std::array<FakeDrive, 4> drives{FakeDrive{clock}, FakeDrive{clock}, FakeDrive{clock},
                                  FakeDrive{clock}};
  std::array<FakeEndcap, 2> endcaps{};
  StrutNode node(0,
                 StrutHardware{can,
                               clock,
                               {&drives[0], &drives[1], &drives[2], &drives[3]},
                               {&endcaps[0], &endcaps[1]},
                               store},
                 make_pool(7, ramp_targets(0.62f, 0.009f)));
  node.set_pool_trust(&verifier, kRobot);
  node.init();
  clock.advance_us(10'000);
  node.step();
  EXPECT_EQ(node.telemetry().pool_error, PoolError::kStoreUnavailable);
  EXPECT_EQ(node.telemetry().pool_source, PoolSource::kBuiltIn);
  EXPECT_TRUE(node.telemetry().fault_word & kFaultPoolInvalid);
  EXPECT_EQ(node.telemetry().cycle_count, 1u);
}

}  // namespace
}  // namespace sb::fw::test
