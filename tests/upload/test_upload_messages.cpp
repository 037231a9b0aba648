// The upload frames of the message table: identifiers, and the typed codec's round trips of every
// field at its extremes (the generic table tests cover the bit layout itself).
#include <gtest/gtest.h>

#include "firmware/protocol/messages.hpp"

namespace sb::fw::proto {
namespace {

TEST(UploadMessages, IdsFollowTheSessionAndStrutPlan) {
  hal::CanFrame f;
  ASSERT_TRUE(encode(UploadBeginMsg{.session = kHostNode}, f));
  EXPECT_EQ(f.id, 0x380 + kHostNode);
  ASSERT_TRUE(encode(UploadDataMsg{.session = kHostNode}, f));
  EXPECT_EQ(f.id, 0x390 + kHostNode);
  ASSERT_TRUE(encode(UploadEndMsg{.session = kHostNode}, f));
  EXPECT_EQ(f.id, 0x3A0 + kHostNode);
  ASSERT_TRUE(encode(UploadCancelMsg{.session = kHostNode}, f));
  EXPECT_EQ(f.id, 0x3B0 + kHostNode);
  ASSERT_TRUE(encode(UploadAckMsg{.strut = 5}, f));
  EXPECT_EQ(f.id, 0x405);
  ASSERT_TRUE(encode(UploadAbortMsg{.strut = 5}, f));
  EXPECT_EQ(f.id, 0x40D);
  EXPECT_FALSE(encode(UploadBeginMsg{.session = kUploadSessions}, f));
  EXPECT_FALSE(encode(UploadAckMsg{.strut = 6}, f));
}

TEST(UploadMessages, TypedRoundTrips) {
  hal::CanFrame f;
  {
    const UploadBeginMsg in{.session = 15,
                            .targets = 0x3F,
                            .size = 1023,
                            .pool_version = 0xBEEF,
                            .pool_crc32 = 0xDEADBEEF};
    UploadBeginMsg out;
    ASSERT_TRUE(encode(in, f));
    ASSERT_TRUE(decode(f, out));
    EXPECT_EQ(out, in);
  }
  {
    const UploadDataMsg in{.session = 3,
                           .sequence = 127,
                           .ack_request = true,
                           .data = {0x01, 0x23, 0x45, 0x67, 0x89, 0xAB, 0xFF}};
    UploadDataMsg out;
    ASSERT_TRUE(encode(in, f));
    // The record bytes sit in payload bytes 1..7 in order, so a candump shows them as sent.
    for (int i = 0; i < kUploadDataBytes; ++i) EXPECT_EQ(f.data[i + 1], in.data[i]);
    EXPECT_EQ(f.data[0], 0x80 | 127);
    ASSERT_TRUE(decode(f, out));
    EXPECT_EQ(out, in);
  }
  {
    const UploadEndMsg in{.session = 0, .transfer_crc32 = 0xFFFFFFFF, .frames = 127};
    UploadEndMsg out;
    ASSERT_TRUE(encode(in, f));
    ASSERT_TRUE(decode(f, out));
    EXPECT_EQ(out, in);
  }
  {
    const UploadCancelMsg in{.session = 9, .targets = 0x21, .reason = 8};
    UploadCancelMsg out;
    ASSERT_TRUE(encode(in, f));
    ASSERT_TRUE(decode(f, out));
    EXPECT_EQ(out, in);
  }
  {
    const UploadAckMsg in{
        .strut = 2, .session = 10, .kind = 3, .last_good = 34, .block_frames = 16};
    UploadAckMsg out;
    ASSERT_TRUE(encode(in, f));
    ASSERT_TRUE(decode(f, out));
    EXPECT_EQ(out, in);
  }
  {
    const UploadAbortMsg in{.strut = 4, .session = 11, .reason = 1, .detail = 10, .last_good = 7};
    UploadAbortMsg out;
    ASSERT_TRUE(encode(in, f));
    ASSERT_TRUE(decode(f, out));
    EXPECT_EQ(out, in);
  }
  {
    const PoolQueryMsg in{.session = 10, .targets = 0x15};
    PoolQueryMsg out;
    ASSERT_TRUE(encode(in, f));
    EXPECT_EQ(f.id, 0x3C0 + 10);
    ASSERT_TRUE(decode(f, out));
    EXPECT_EQ(out, in);
  }
  {
    const PoolSlotMsg in{.strut = 5,
                         .slot = 1,
                         .role = SlotRole::kPrevious,
                         .state = 14,
                         .pool_version = 0xABCDEF,
                         .pool_crc32 = 0x01234567};
    PoolSlotMsg out;
    ASSERT_TRUE(encode(in, f));
    EXPECT_EQ(f.id, 0x415);
    ASSERT_TRUE(decode(f, out));
    EXPECT_EQ(out, in);
  }
  {
    const PoolSlotOriginMsg in{.strut = 5,
                               .slot = 1,
                               .signer = SlotSigner::kRotatedKey,
                               .signer_id = {0xAB, 0x00, 0xFF},
                               .origin = {'e', 'v', 'o', 'l'}};
    PoolSlotOriginMsg out;
    ASSERT_TRUE(encode(in, f));
    EXPECT_EQ(f.id, 0x41D);
    ASSERT_TRUE(decode(f, out));
    EXPECT_EQ(out, in);
    PoolSlotMsg not_a_slot;
    EXPECT_FALSE(decode(f, not_a_slot));
  }
}

TEST(UploadMessages, AckAndAbortAreNotMistakenForEachOther) {
  hal::CanFrame f;
  ASSERT_TRUE(encode(UploadAckMsg{.strut = 1, .session = 10, .kind = 1}, f));
  UploadAbortMsg abort_out;
  EXPECT_FALSE(decode(f, abort_out));
  ASSERT_TRUE(encode(UploadDataMsg{.session = 10, .sequence = 1}, f));
  UploadBeginMsg begin_out;
  EXPECT_FALSE(decode(f, begin_out));
}

}  // namespace
}  // namespace sb::fw::proto
