// Proves that every byte a board puts on the bus or into its store is the same on every target:
// golden frames and records, written out by hand from the layouts in message_table.hpp, pool.hpp
// and key_record.hpp, so a 32-bit or big-endian build that packed differently fails here (the
// cross presets run this file under qemu-user).
#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <type_traits>
#include <vector>

#include "firmware/control/key_record.hpp"
#include "firmware/control/pool.hpp"
#include "firmware/protocol/messages.hpp"
#include "hal/can_frame.hpp"
#include "hal/crc32.hpp"
#include "hal/policy_store.hpp"

namespace sb::fw::test {
namespace {

std::vector<std::uint8_t> payload(const hal::CanFrame& f) {
  return {f.data.begin(), f.data.begin() + f.dlc};
}

// The frames and records are built from these types by value, never copied as raw memory; what
// must hold is that they stay plain values of one size everywhere.
static_assert(std::is_trivially_copyable_v<hal::CanFrame>);
static_assert(sizeof(hal::CanFrame::data) == 8);
static_assert(alignof(std::uint64_t) <= 8);
static_assert(kPoolRecordBytes == 232, "the pool record layout of pool.hpp");
static_assert(kPoolTargetsOffset == 12 && kPoolOriginKindOffset == 108 &&
              kPoolDigestOffset == 124 && kPoolKeyIdOffset == 156 && kPoolSignatureOffset == 164 &&
              kPoolCrcOffset == 228);
static_assert(kKeyRecordBytes == 120 && kKeyRecordSignatureOffset == 52 &&
              kKeyRecordCrcOffset == 116);

TEST(WireLayout, StrutStatusFrameBytes) {
  const proto::StrutStatusMsg m{.strut = 3,
                                .contact_lo = true,
                                .contact_hi = false,
                                .contact_valid = true,
                                .recovery = 2,
                                .recovery_gave_up = false,
                                .drives_settled = true,
                                .sequence = 0x5A,
                                .face = 17,
                                .flop_state = 40,
                                .pool_version = 0x1234,
                                .pool_crc8 = 0xC3,
                                .fault_word = 0x81};
  hal::CanFrame f;
  ASSERT_TRUE(proto::encode(m, f));
  EXPECT_EQ(f.id, 0x083);
  // byte 0: bit 0 lo, bit 2 valid, bits 3..5 recovery 2, bit 7 settled.
  const std::vector<std::uint8_t> want{0x95, 0x5A, 17, 40, 0x34, 0x12, 0xC3, 0x81};
  EXPECT_EQ(payload(f), want);
}

TEST(WireLayout, MuscleSetpointIsFourLittleEndianTenthMillimetres) {
  hal::CanFrame f;
  ASSERT_TRUE(proto::encode(
      proto::MuscleSetpointMsg{.strut = 5, .rest_length_m = {0.6f, 0.8191f, 1.0f, 1.1f}}, f));
  EXPECT_EQ(f.id, 0x205);
  // 6000 = 0x1770, 8191 = 0x1FFF, 10000 = 0x2710, 11000 = 0x2AF8.
  const std::vector<std::uint8_t> want{0x70, 0x17, 0xFF, 0x1F, 0x10, 0x27, 0xF8, 0x2A};
  EXPECT_EQ(payload(f), want);
}

TEST(WireLayout, GoalDirectionIsSignedLittleEndian) {
  hal::CanFrame f;
  ASSERT_TRUE(proto::encode(
      proto::GoalMsg{.direction_body = {1.0f, -1.0f, 0.0f}, .sequence = 7, .valid = true}, f));
  EXPECT_EQ(f.id, 0x100);
  // +32767 = 0x7FFF, -32767 = 0x8001 (two's complement).
  const std::vector<std::uint8_t> want{0xFF, 0x7F, 0x01, 0x80, 0x00, 0x00, 0x07, 0x01};
  EXPECT_EQ(payload(f), want);
  proto::GoalMsg back;
  ASSERT_TRUE(proto::decode(f, back));
  EXPECT_NEAR(back.direction_body.y, -1.0f, 1e-6f);
}

TEST(WireLayout, HeartbeatCarriesTheFirmwareVersionInItsLastTwoBytes) {
  hal::CanFrame f;
  ASSERT_TRUE(proto::encode(proto::HeartbeatMsg{.node = 2,
                                                .state = proto::NodeState::kRunning,
                                                .sequence = 9,
                                                .uptime_s = 0x00020304u,
                                                .estop_source = 0x0A,
                                                .firmware_version = 0x17AE},
                            f));
  EXPECT_EQ(f.id, 0x302);
  // Uptime 24 bits, then the e-stop source, then the version.
  const std::vector<std::uint8_t> want{1, 9, 0x04, 0x03, 0x02, 0x0A, 0xAE, 0x17};
  EXPECT_EQ(payload(f), want);
}

TEST(WireLayout, PoolRecordIsLittleEndianAtItsDocumentedOffsets) {
  PoolTargets t{};
  for (auto& kind : t) kind.fill(0.85f);
  t[1][23] = 0.6001f;
  const Pool pool = make_pool(0x01020304u, t);
  std::array<std::uint8_t, hal::kPolicySlotBytes> buf{};
  ASSERT_EQ(serialize_pool(pool, buf), kPoolRecordBytes);
  EXPECT_EQ((std::vector<std::uint8_t>{buf.begin(), buf.begin() + 12}),
            (std::vector<std::uint8_t>{'S', 'B', 'P', 'L', 2, 0, 48, 0, 0x04, 0x03, 0x02, 0x01}));
  // Target 0 and the last one: 8500 = 0x2134, 6001 = 0x1771.
  EXPECT_EQ(buf[12], 0x34);
  EXPECT_EQ(buf[13], 0x21);
  EXPECT_EQ(buf[12 + 2 * 47], 0x71);
  EXPECT_EQ(buf[12 + 2 * 47 + 1], 0x17);
  // The record CRC, little-endian at 228, is the CRC-32 of bytes 0..227.
  const std::uint32_t crc = crc32(std::span<const std::uint8_t>(buf.data(), kPoolCrcOffset));
  EXPECT_EQ(
      buf[228] | (buf[229] << 8) | (buf[230] << 16) | (static_cast<std::uint32_t>(buf[231]) << 24),
      crc);
  Pool back;
  ASSERT_EQ(parse_pool(std::span<const std::uint8_t>(buf.data(), kPoolRecordBytes),
                       RestLengthLimits{}, back),
            PoolError::kOk);
  EXPECT_EQ(back.version, pool.version);
  EXPECT_EQ(back.crc32, pool.crc32);
}

TEST(WireLayout, KeyRecordSerialIsLittleEndian) {
  KeyRecord r;
  r.serial = 0xA1B2C3D4u;
  r.key[0] = 0x11;
  r.signer[7] = 0x22;
  std::array<std::uint8_t, hal::kKeyRecordMaxBytes> buf{};
  ASSERT_EQ(serialize_key_record(r, buf), kKeyRecordBytes);
  EXPECT_EQ((std::vector<std::uint8_t>{buf.begin(), buf.begin() + 12}),
            (std::vector<std::uint8_t>{'S', 'B', 'K', 'R', 1, 0, 0, 0, 0xD4, 0xC3, 0xB2, 0xA1}));
  EXPECT_EQ(buf[kKeyRecordKeyOffset], 0x11);
  EXPECT_EQ(buf[kKeyRecordSignerOffset + 7], 0x22);
}

}  // namespace
}  // namespace sb::fw::test
