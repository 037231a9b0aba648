// The host's UploadClient without a bus: the frames it sends for each answer, resending from the
// slowest board's last good frame, aborts reported with their reason, silence timed out after
// max_retries repeats (and the board cancelled), and the end and its stored answers.
#include <gtest/gtest.h>

#include "tests/unit/fake_verifier.hpp"
#include "tests/unit/strut_bench.hpp"
#include "tools/upload/upload_client.hpp"

namespace sb::upload {
namespace {

using fw::upload::AbortReason;
using fw::upload::AckKind;
constexpr int kSession = fw::proto::kHostNode;

std::vector<std::uint8_t> a_record() {
  const auto r = fw::test::fake_signed_record(
      fw::make_pool(321, fw::test::ramp_targets(0.64f, 0.004f)), fw::test::fake_key(1));
  return {r.begin(), r.end()};
}

hal::CanFrame ack(int strut, AckKind kind, int last_good, int block = 16) {
  hal::CanFrame f;
  fw::proto::encode(fw::proto::UploadAckMsg{.strut = strut,
                                            .session = kSession,
                                            .kind = static_cast<std::uint8_t>(kind),
                                            .last_good = static_cast<std::uint8_t>(last_good),
                                            .block_frames = static_cast<std::uint8_t>(block)},
                    f);
  return f;
}

std::vector<fw::proto::UploadDataMsg> data_of(const std::vector<hal::CanFrame>& frames) {
  std::vector<fw::proto::UploadDataMsg> out;
  for (const hal::CanFrame& f : frames) {
    fw::proto::UploadDataMsg m;
    if (fw::proto::decode(f, m)) out.push_back(m);
  }
  return out;
}

TEST(UploadClient, BeginBlocksFromTheSlowestBoardEndAndStored) {
  const auto record = a_record();
  UploadClient c(record, {1, 4});
  const auto begin = c.start(0);
  ASSERT_EQ(begin.size(), 1u);
  fw::proto::UploadBeginMsg b;
  ASSERT_TRUE(fw::proto::decode(begin[0], b));
  EXPECT_EQ(b.session, kSession);
  EXPECT_EQ(b.targets, (1u << 1) | (1u << 4));
  EXPECT_EQ(b.size, record.size());
  EXPECT_EQ(b.pool_version, 321);

  EXPECT_TRUE(c.on_frame(ack(1, AckKind::kBegun, 0, 16), 10).empty()) << "waits for strut 4";
  // Strut 4 asks for smaller blocks: both get blocks of 8.
  auto block = data_of(c.on_frame(ack(4, AckKind::kBegun, 0, 8), 20));
  ASSERT_EQ(block.size(), 8u);
  EXPECT_EQ(block.front().sequence, 1);
  EXPECT_FALSE(block[6].ack_request);
  EXPECT_TRUE(block[7].ack_request);
  for (int i = 0; i < 7; ++i) EXPECT_EQ(block[0].data[i], record[i]);

  // Strut 1 got all 8, strut 4 only 5: the next block starts at 6 for both.
  EXPECT_TRUE(c.on_frame(ack(1, AckKind::kBlock, 8), 30).empty());
  block = data_of(c.on_frame(ack(4, AckKind::kBlock, 5), 40));
  ASSERT_EQ(block.size(), 8u);
  EXPECT_EQ(block.front().sequence, 6);
  EXPECT_EQ(block.back().sequence, 13);
  for (int last = 13; last < 34;) {
    c.on_frame(ack(1, AckKind::kBlock, last), 50);
    block = data_of(c.on_frame(ack(4, AckKind::kBlock, last), 50));
    if (block.empty()) break;
    last = block.back().sequence;
  }
  // Both confirmed 34: the end frame, then done once both stored.
  c.on_frame(ack(1, AckKind::kBlock, 34), 60);
  const auto end = c.on_frame(ack(4, AckKind::kBlock, 34), 60);
  ASSERT_EQ(end.size(), 1u);
  fw::proto::UploadEndMsg e;
  ASSERT_TRUE(fw::proto::decode(end[0], e));
  EXPECT_EQ(e.transfer_crc32, sb::crc32(record));
  EXPECT_EQ(e.frames, 34);
  c.on_frame(ack(4, AckKind::kStored, 34), 70);
  EXPECT_FALSE(c.done());
  c.on_frame(ack(1, AckKind::kStored, 34), 80);
  EXPECT_TRUE(c.done());
  EXPECT_TRUE(c.all_ok());
}

TEST(UploadClient, AnAbortIsReportedWithItsReasonAndTheOthersCarryOn) {
  UploadClient c(a_record(), {0, 2});
  c.start(0);
  hal::CanFrame f;
  fw::proto::encode(
      fw::proto::UploadAbortMsg{.strut = 2,
                                .session = kSession,
                                .reason = static_cast<std::uint8_t>(AbortReason::kBusy),
                                .detail = 11},
      f);
  EXPECT_TRUE(c.on_frame(f, 5).empty());
  EXPECT_FALSE(data_of(c.on_frame(ack(0, AckKind::kBegun, 0), 10)).empty());
  const BoardResult& r = c.results()[1];
  EXPECT_EQ(r.outcome, BoardOutcome::kAborted);
  EXPECT_EQ(describe(r), "aborted: busy (held by session 11), 0 frames confirmed");
  // Answers of another session or an unaddressed board change nothing.
  fw::proto::encode(fw::proto::UploadAbortMsg{.strut = 0, .session = 3, .reason = 4}, f);
  c.on_frame(f, 20);
  c.on_frame(ack(5, AckKind::kBlock, 16), 20);
  EXPECT_EQ(c.results()[0].outcome, BoardOutcome::kPending);
}

TEST(UploadClient, SilenceIsRepeatedThenTimedOutAndCancelled) {
  UploadClientConfig cfg;
  cfg.max_retries = 2;
  UploadClient c(a_record(), {3}, cfg);
  c.start(0);
  EXPECT_TRUE(c.poll(cfg.ack_timeout_us - 1).empty());
  for (int i = 1; i <= 2; ++i) {
    const auto again = c.poll(static_cast<std::uint64_t>(i) * cfg.ack_timeout_us);
    ASSERT_EQ(again.size(), 1u);
    fw::proto::UploadBeginMsg b;
    EXPECT_TRUE(fw::proto::decode(again[0], b)) << "the begin, repeated";
  }
  const auto last = c.poll(std::uint64_t{3} * cfg.ack_timeout_us);
  ASSERT_EQ(last.size(), 1u);
  fw::proto::UploadCancelMsg cancel;
  ASSERT_TRUE(fw::proto::decode(last[0], cancel));
  EXPECT_EQ(cancel.targets, 1u << 3);
  EXPECT_EQ(cancel.reason, static_cast<std::uint8_t>(AbortReason::kTimeout));
  EXPECT_TRUE(c.done());
  EXPECT_FALSE(c.all_ok());
  EXPECT_EQ(c.results()[0].outcome, BoardOutcome::kTimedOut);
  EXPECT_EQ(c.results()[0].retries, 3);
}

TEST(UploadClient, ALostBlockAckResendsTheBlock) {
  UploadClient c(a_record(), {0});
  c.start(0);
  const auto first = data_of(c.on_frame(ack(0, AckKind::kBegun, 0), 1));
  ASSERT_EQ(first.size(), 16u);
  const auto again = data_of(c.poll(1 + UploadClientConfig{}.ack_timeout_us));
  ASSERT_EQ(again.size(), 16u);
  EXPECT_EQ(again.front().sequence, 1);
  EXPECT_TRUE(again.back().ack_request);
  EXPECT_EQ(c.results()[0].retries, 1);
}

}  // namespace
}  // namespace sb::upload
