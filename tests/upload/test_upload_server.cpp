// The board's side of the upload (firmware/upload/upload_server.hpp) without a bus: a whole
// transfer stores exactly the bytes sent in the inactive slot; dropped, duplicated, reordered and
// corrupted frames, a wrong CRC at the end, a silent host, a second host, refused records
// (unsigned, another key, lengths out of range with a right CRC, not the announced pool) and
// uploads while rolling never write anything but the record sent.
#include <gtest/gtest.h>

#include <algorithm>

#include "tests/unit/fake_verifier.hpp"
#include "tests/unit/firmware_fakes.hpp"
#include "tests/unit/signed_commands.hpp"
#include "tests/unit/strut_bench.hpp"
#include "tests/upload/upload_frames.hpp"

namespace sb::fw::test {
namespace {

using upload::AbortReason;
using upload::AckKind;

constexpr int kStrut = 2;
constexpr std::uint8_t kMe = 1u << kStrut;
const hal::PublicKey kRobot = fake_key(1);
const hal::PublicKey kStranger = fake_key(3);

class UploadServerTest : public testing::Test {
 protected:
  UploadServerTest() : server(kStrut, can, store, trust, RestLengthLimits{}, UploadConfig{}) {
    trust.verifier = &verifier;
    trust.robot_key = kRobot;
    server.step(now, true);  // the robot holds
  }

  void feed(const hal::CanFrame& f) { EXPECT_TRUE(server.on_frame(f, now)); }
  // Frames first..last, asking for an ack on the last.
  void feed_block(std::span<const std::uint8_t> rec, int first, int last, int session = kSession) {
    for (int s = first; s <= last; ++s) feed(data_frame(rec, s, s == last, session));
  }
  void feed_all(std::span<const std::uint8_t> rec, int session = kSession) {
    const int n = upload_frames_for(rec.size());
    for (int first = 1; first <= n; first += 16)
      feed_block(rec, first, std::min(n, first + 15), session);
  }
  void tick(std::uint64_t dt_us = 10'000, bool may_write = true) {
    now += dt_us;
    server.step(now, may_write);
  }
  std::vector<proto::UploadAckMsg> acks() const { return sent_of<proto::UploadAckMsg>(can); }
  std::vector<proto::UploadAbortMsg> aborts() const { return sent_of<proto::UploadAbortMsg>(can); }
  bool stored_ok() const {
    const auto a = acks();
    return !a.empty() && a.back().kind == static_cast<std::uint8_t>(AckKind::kStored);
  }
  bool slot_holds(int slot, std::span<const std::uint8_t> rec) const {
    return store.sizes[slot] == rec.size() &&
           std::equal(rec.begin(), rec.end(), store.slots[slot].begin());
  }
  bool nothing_written() const { return store.sizes[0] == 0 && store.sizes[1] == 0; }

  std::uint64_t now = 5'000'000;
  FakeCanPort can;
  FakeStore store;
  FakeVerifier verifier;
  PoolTrust trust;
  UploadServer server;
  Pool pool = make_pool(0x10203, ramp_targets(0.65f, 0.003f));
  std::array<std::uint8_t, kPoolRecordBytes> record = fake_signed_record(pool, kRobot);
};

TEST_F(UploadServerTest, AFullTransferStoresExactlyTheBytesSentInTheInactiveSlot) {
  store.active = 1;  // slot 1 runs; the upload must go to slot 0
  feed(begin_frame(record, 0x3F));
  ASSERT_EQ(acks().size(), 1u);
  EXPECT_EQ(acks()[0].kind, static_cast<std::uint8_t>(AckKind::kBegun));
  EXPECT_EQ(acks()[0].session, kSession);
  EXPECT_EQ(acks()[0].block_frames, 16);
  EXPECT_TRUE(server.busy());
  EXPECT_EQ(server.holder(), kSession);

  const int n = upload_frames_for(record.size());
  ASSERT_EQ(n, 34);
  feed_all(record);
  const auto block_acks = acks();
  ASSERT_EQ(block_acks.size(), 4u);
  EXPECT_EQ(block_acks[1].last_good, 16);
  EXPECT_EQ(block_acks[2].last_good, 32);
  EXPECT_EQ(block_acks[3].last_good, 34);
  feed(end_frame(record));
  EXPECT_TRUE(nothing_written()) << "the record is checked and written in step(), not on receipt";
  tick();
  ASSERT_TRUE(stored_ok());
  EXPECT_TRUE(slot_holds(0, record));
  EXPECT_EQ(store.active, 1) << "an upload never activates";
  EXPECT_FALSE(server.busy());
  EXPECT_EQ(server.stats().stored, 1u);
  EXPECT_EQ(server.stats().last_stored_version, 0x10203u);
  EXPECT_EQ(server.stats().last_stored_crc32, pool.crc32);
  EXPECT_EQ(server.stats().last_stored_slot, 0);
  EXPECT_TRUE(aborts().empty());
}

TEST_F(UploadServerTest, ADroppedFrameIsResentFromTheLastGoodOne) {
  feed(begin_frame(record, kMe));
  for (int s = 1; s <= 16; ++s) {
    if (s != 5) feed(data_frame(record, s, s == 16));
  }
  ASSERT_EQ(acks().back().last_good, 4) << "frames after the gap are not taken";
  EXPECT_EQ(server.stats().out_of_order, 11u);
  feed_block(record, 5, 20);
  EXPECT_EQ(acks().back().last_good, 20);
  feed_block(record, 21, 34);
  feed(end_frame(record));
  tick();
  ASSERT_TRUE(stored_ok());
  EXPECT_TRUE(slot_holds(0, record));
}

TEST_F(UploadServerTest, DuplicatedAndReorderedFramesNeverChangeTheBytes) {
  feed(begin_frame(record, kMe));
  // 1 2 2 4 3 3 5 1 ... : a duplicate is ignored, a frame ahead of its turn is dropped.
  for (int s : {1, 2, 2, 4, 3, 3, 5, 1, 4}) feed(data_frame(record, s, false));
  feed(data_frame(record, 6, true));
  EXPECT_EQ(acks().back().last_good, 4) << "1 2 3 4 arrived in turn; 5 and 6 came too early";
  EXPECT_GE(server.stats().duplicates, 3u);
  EXPECT_GE(server.stats().out_of_order, 1u);
  // The last block twice over, and an old ack request replayed.
  feed_block(record, 5, 20);
  feed_block(record, 21, 34);
  feed_block(record, 20, 34);
  feed(data_frame(record, 3, true));
  EXPECT_EQ(acks().back().last_good, 34);
  feed(end_frame(record));
  tick();
  ASSERT_TRUE(stored_ok());
  EXPECT_TRUE(slot_holds(0, record));
}

TEST_F(UploadServerTest, ACorruptedFrameOrAWrongEndCrcIsACrcMismatchAndWritesNothing) {
  feed(begin_frame(record, kMe));
  for (int s = 1; s <= 34; ++s) {
    hal::CanFrame f = data_frame(record, s, s == 34);
    if (s == 9) f.data[3] ^= 0x10;  // a payload that still has a valid CAN CRC
    feed(f);
  }
  feed(end_frame(record));
  tick();
  ASSERT_EQ(aborts().size(), 1u);
  EXPECT_EQ(aborts()[0].reason, static_cast<std::uint8_t>(AbortReason::kCrcMismatch));
  EXPECT_FALSE(server.busy());
  EXPECT_TRUE(nothing_written());

  // A clean transfer whose end frame names another CRC, and one whose end comes too early.
  feed(begin_frame(record, kMe));
  feed_all(record);
  hal::CanFrame end = end_frame(record);
  end.data[0] ^= 0x01;
  feed(end);
  tick();
  EXPECT_EQ(aborts().back().reason, static_cast<std::uint8_t>(AbortReason::kCrcMismatch));
  feed(begin_frame(record, kMe));
  feed_block(record, 1, 16);
  feed(end_frame(record));
  EXPECT_EQ(aborts().back().reason, static_cast<std::uint8_t>(AbortReason::kCrcMismatch));
  EXPECT_EQ(aborts().back().last_good, 16);
  tick();
  EXPECT_TRUE(nothing_written());
}

TEST_F(UploadServerTest, ASilentHostTimesOutAndReleasesTheBoard) {
  feed(begin_frame(record, kMe));
  feed_block(record, 1, 8);
  for (int i = 0; i < 99; ++i) tick();  // 0.99 s: still held
  EXPECT_TRUE(server.busy());
  tick(20'000);
  ASSERT_EQ(aborts().size(), 1u);
  EXPECT_EQ(aborts()[0].reason, static_cast<std::uint8_t>(AbortReason::kTimeout));
  EXPECT_EQ(aborts()[0].last_good, 8);
  EXPECT_FALSE(server.busy());
  // Late frames of the dead session change nothing; a new session starts cleanly.
  feed_block(record, 9, 34);
  feed(end_frame(record));
  tick();
  EXPECT_TRUE(nothing_written());
  feed(begin_frame(record, kMe, 11));
  feed_all(record, 11);
  feed(end_frame(record, 11));
  tick();
  ASSERT_TRUE(stored_ok());
  EXPECT_EQ(acks().back().session, 11);
}

TEST_F(UploadServerTest, ASecondHostGetsBusyWithTheHoldersSessionAndCannotDisturbIt) {
  feed(begin_frame(record, kMe, 10));
  feed_block(record, 1, 16);
  const auto other = fake_signed_record(make_pool(99, ramp_targets(0.7f, 0.002f)), kRobot);
  feed(begin_frame(other, kMe, 12));
  ASSERT_EQ(aborts().size(), 1u);
  EXPECT_EQ(aborts()[0].session, 12);
  EXPECT_EQ(aborts()[0].reason, static_cast<std::uint8_t>(AbortReason::kBusy));
  EXPECT_EQ(aborts()[0].detail, 10);
  // Its data, end and cancel are not the holder's.
  feed_block(other, 1, 34, 12);
  feed(end_frame(other, 12));
  proto::UploadCancelMsg cancel{.session = 12, .targets = kMe, .reason = 9};
  hal::CanFrame f;
  proto::encode(cancel, f);
  feed(f);
  EXPECT_EQ(server.holder(), 10);
  feed_block(record, 17, 34);
  feed(end_frame(record, 10));
  tick();
  ASSERT_TRUE(stored_ok());
  EXPECT_TRUE(slot_holds(0, record));
}

TEST_F(UploadServerTest, TheHoldersCancelDropsTheTransfer) {
  feed(begin_frame(record, kMe));
  feed_block(record, 1, 34);
  proto::UploadCancelMsg cancel{.session = kSession, .targets = kMe, .reason = 9};
  hal::CanFrame f;
  proto::encode(cancel, f);
  feed(f);
  EXPECT_FALSE(server.busy());
  feed(end_frame(record));
  tick();
  EXPECT_TRUE(nothing_written());
}

TEST_F(UploadServerTest, RefusedRecordsAreNeverWrittenAndSayWhy) {
  std::array<std::uint8_t, kPoolRecordBytes> unsigned_record{};
  serialize_pool(pool, unsigned_record);
  // Lengths outside 0.6-1.1 m under a right record CRC (and a valid fake signature).
  PoolRecord wide;
  wide.pool = pool;
  wide.provenance.origin_kind = {'t', 'e', 's', 't'};
  wide.signature.key_id = key_id_of(kRobot);
  std::array<std::uint8_t, kPoolRecordBytes> out_of_range{};
  serialize_pool(wide, out_of_range);
  out_of_range[kPoolTargetsOffset] = 0x10;  // 0x2710 + ... : target 0 well above 1.1 m
  out_of_range[kPoolTargetsOffset + 1] = 0x30;
  const std::uint32_t crc = crc32(std::span(out_of_range).first(kPoolCrcOffset));
  for (std::size_t i = 0; i < 4; ++i)
    out_of_range[kPoolCrcOffset + i] = static_cast<std::uint8_t>(crc >> (8 * i));
  struct Case {
    const char* what;
    std::span<const std::uint8_t> bytes;
    PoolError why;
  };
  const auto stranger = fake_signed_record(pool, kStranger);
  const Case cases[] = {
      {"unsigned", unsigned_record, PoolError::kUnsigned},
      {"another key", stranger, PoolError::kUnknownSigner},
      {"out of range", out_of_range, PoolError::kOutOfRange},
  };
  for (const Case& c : cases) {
    proto::UploadBeginMsg b{.session = kSession,
                            .targets = kMe,
                            .size = static_cast<std::uint16_t>(c.bytes.size()),
                            .pool_version = static_cast<std::uint16_t>(pool.version),
                            .pool_crc32 = pool.crc32};
    hal::CanFrame f;
    proto::encode(b, f);
    feed(f);
    feed_all(c.bytes);
    feed(end_frame(c.bytes));
    tick();
    ASSERT_FALSE(aborts().empty()) << c.what;
    EXPECT_EQ(aborts().back().reason, static_cast<std::uint8_t>(AbortReason::kRefused)) << c.what;
    EXPECT_EQ(aborts().back().detail, static_cast<std::uint8_t>(c.why)) << c.what;
    EXPECT_EQ(server.stats().last_pool_error, c.why) << c.what;
    EXPECT_TRUE(nothing_written()) << c.what;
    EXPECT_FALSE(server.busy());
  }
}

TEST_F(UploadServerTest, ARecordThatIsNotThePoolAnnouncedIsRefused) {
  proto::UploadBeginMsg b{.session = kSession,
                          .targets = kMe,
                          .size = static_cast<std::uint16_t>(record.size()),
                          .pool_version = static_cast<std::uint16_t>(pool.version + 1),
                          .pool_crc32 = pool.crc32};
  hal::CanFrame f;
  proto::encode(b, f);
  feed(f);
  feed_all(record);
  feed(end_frame(record));
  tick();
  ASSERT_EQ(aborts().size(), 1u);
  EXPECT_EQ(aborts()[0].reason, static_cast<std::uint8_t>(AbortReason::kNotAnnounced));
  EXPECT_TRUE(nothing_written());
}

TEST_F(UploadServerTest, NothingIsWrittenWhileTheRobotRolls) {
  tick(10'000, /*may_write=*/false);
  feed(begin_frame(record, kMe));
  ASSERT_EQ(aborts().size(), 1u);
  EXPECT_EQ(aborts()[0].reason, static_cast<std::uint8_t>(AbortReason::kRolling));
  EXPECT_FALSE(server.busy());
  // Begun while holding, rolling by the time the record is complete.
  tick();
  feed(begin_frame(record, kMe));
  feed_all(record);
  feed(end_frame(record));
  tick(10'000, /*may_write=*/false);
  EXPECT_EQ(aborts().back().reason, static_cast<std::uint8_t>(AbortReason::kRolling));
  EXPECT_TRUE(nothing_written());
}

TEST_F(UploadServerTest, SequenceAndSizeAreCheckedWhereTheyEnter) {
  proto::UploadBeginMsg b{.session = kSession, .targets = kMe, .size = 600};
  hal::CanFrame f;
  proto::encode(b, f);
  feed(f);
  EXPECT_EQ(aborts().back().reason, static_cast<std::uint8_t>(AbortReason::kBadSize));
  b.size = 0;
  proto::encode(b, f);
  feed(f);
  EXPECT_EQ(aborts().back().reason, static_cast<std::uint8_t>(AbortReason::kBadSize));
  EXPECT_FALSE(server.busy());

  feed(begin_frame(record, kMe));
  proto::UploadDataMsg d{.session = kSession, .sequence = 35};
  proto::encode(d, f);
  feed(f);
  EXPECT_EQ(aborts().back().reason, static_cast<std::uint8_t>(AbortReason::kBadSequence));
  EXPECT_EQ(aborts().back().detail, 35);
  EXPECT_FALSE(server.busy());
  feed(begin_frame(record, kMe));
  d.sequence = 0;
  proto::encode(d, f);
  feed(f);
  EXPECT_EQ(aborts().back().reason, static_cast<std::uint8_t>(AbortReason::kBadSequence));
  EXPECT_TRUE(nothing_written());
}

TEST_F(UploadServerTest, ABoardThatIsNotATargetStaysOutOfIt) {
  feed(begin_frame(record, static_cast<std::uint8_t>(0x3F & ~kMe)));
  feed_all(record);
  feed(end_frame(record));
  tick();
  EXPECT_TRUE(can.sent.size() == 0);
  EXPECT_TRUE(nothing_written());
  hal::CanFrame status;
  proto::encode(proto::StrutStatusMsg{.strut = 1}, status);
  EXPECT_FALSE(server.on_frame(status, now));
}

TEST_F(UploadServerTest, APoolQueryIsAnsweredOneSlotPerCycleWithTheBootChecks) {
  const auto foreign = fake_signed_record(make_pool(55, ramp_targets(0.7f, 0.001f)), kStranger);
  std::copy(foreign.begin(), foreign.end(), store.slots[0].begin());
  store.sizes[0] = foreign.size();
  std::copy(record.begin(), record.end(), store.slots[1].begin());
  store.sizes[1] = record.size();
  store.active = 1;
  store.previous = 0;
  server.store_changed();  // written behind the server's back, as a command's activation is
  hal::CanFrame f;
  proto::encode(proto::PoolQueryMsg{.session = kSession, .targets = 0x3F}, f);
  feed(f);
  tick();
  auto slots = sent_of<proto::PoolSlotMsg>(can);
  ASSERT_EQ(slots.size(), 1u);
  EXPECT_EQ(slots[0].strut, kStrut);
  EXPECT_EQ(slots[0].slot, 0);
  EXPECT_EQ(slots[0].role, proto::SlotRole::kPrevious);
  EXPECT_EQ(slots[0].state, static_cast<std::uint8_t>(PoolError::kUnknownSigner));
  EXPECT_EQ(slots[0].pool_version, 55u) << "a refused record still names its pool";
  tick();
  tick();
  slots = sent_of<proto::PoolSlotMsg>(can);
  ASSERT_EQ(slots.size(), 2u) << "two slots, then silence";
  EXPECT_EQ(slots[1].slot, 1);
  EXPECT_EQ(slots[1].role, proto::SlotRole::kActive);
  EXPECT_EQ(slots[1].state, static_cast<std::uint8_t>(PoolError::kOk));
  EXPECT_EQ(slots[1].pool_version, 0x10203u);
  EXPECT_EQ(slots[1].pool_crc32, pool.crc32);
  // Each followed by who signed it and where it came from.
  const auto origins = sent_of<proto::PoolSlotOriginMsg>(can);
  ASSERT_EQ(origins.size(), 2u);
  EXPECT_EQ(origins[0].signer, proto::SlotSigner::kOther) << "a key the board does not trust";
  EXPECT_EQ(origins[0].signer_id[0], key_id_of(kStranger)[0]);
  EXPECT_EQ(origins[1].signer, proto::SlotSigner::kRobotKey);
  EXPECT_EQ(origins[1].signer_id[2], key_id_of(kRobot)[2]);
  EXPECT_EQ(std::string(origins[1].origin.data(), 4), "test");
  // Not addressed: no answer; an empty slot is kEmpty.
  store.sizes[0] = 0;
  server.store_changed();
  proto::encode(proto::PoolQueryMsg{.session = kSession, .targets = 0x01}, f);
  feed(f);
  tick();
  EXPECT_EQ(sent_of<proto::PoolSlotMsg>(can).size(), 2u);
  proto::encode(proto::PoolQueryMsg{.session = kSession, .targets = kMe}, f);
  feed(f);
  tick();
  slots = sent_of<proto::PoolSlotMsg>(can);
  ASSERT_EQ(slots.size(), 3u);
  EXPECT_EQ(slots[2].state, static_cast<std::uint8_t>(PoolError::kEmpty));
  EXPECT_EQ(slots[2].pool_version, 0u);
  EXPECT_EQ(sent_of<proto::PoolSlotOriginMsg>(can).back().signer, proto::SlotSigner::kNone);
}

// The same through StrutNode: the frames pass its filters, it stores while holding and refuses
// while rolling, and the status frame keeps naming the active pool.
TEST(StrutNodeUpload, StoresWhileHoldingAndRefusesWhileRolling) {
  StrutBench b(kStrut);
  FakeVerifier verifier;
  b.node.set_pool_trust(&verifier, kRobot);
  ASSERT_TRUE(b.node.init());
  const Pool pool = make_pool(77, ramp_targets(0.66f, 0.003f));
  const auto record = fake_signed_record(pool, kRobot);
  const auto upload_all = [&] {
    b.push(begin_frame(record, kMe));
    b.cycle();
    for (int s = 1; s <= 34; ++s) b.push(data_frame(record, s, s % 16 == 0 || s == 34));
    b.push(end_frame(record));
    b.cycle(2);
  };
  b.cycle(5);  // no goal: the board holds
  upload_all();
  EXPECT_EQ(b.node.upload().stats().stored, 1u);
  EXPECT_EQ(b.store.sizes[0], record.size());
  EXPECT_NE(b.node.telemetry().pool_version, 77u) << "stored, not activated";

  b.store.sizes = {};
  b.set_contacts(topo::face_node_mask(0));
  b.set_goal(to_vec3f(topo::kFaceList[0].edge_outward_x6(0)));
  b.cycle(10);
  ASSERT_EQ(b.node.telemetry().fault_word, 0) << "rolling";
  upload_all();
  EXPECT_EQ(b.node.upload().stats().stored, 1u);
  EXPECT_EQ(b.node.upload().stats().last_abort, AbortReason::kRolling);
  EXPECT_EQ(b.store.sizes[0], 0u);
}

// A flood of pool queries: answered from the summary made after the last store change, so the
// steps that answer read no slot and check no signature; the answers alternate between the slots
// (none starves) and follow an upload that rewrote a slot.
TEST_F(UploadServerTest, APoolQueryFloodReadsNoSlotAndChecksNoSignatureInTheStep) {
  std::copy(record.begin(), record.end(), store.slots[1].begin());
  store.sizes[1] = record.size();
  store.active = 1;
  server.store_changed();
  tick();  // the summary is made (inline worker: in this step)
  hal::CanFrame query;
  proto::encode(proto::PoolQueryMsg{.session = kSession, .targets = kMe}, query);
  const auto flood = [&](int cycles) {
    can.sent.clear();
    const int reads = store.reads;
    const int checks = verifier.calls;
    for (int c = 0; c < cycles; ++c) {
      for (int i = 0; i < 20; ++i) feed(query);
      tick();
    }
    EXPECT_EQ(store.reads, reads) << "a query read the store in step()";
    EXPECT_EQ(verifier.calls, checks) << "a query checked a signature in step()";
    return sent_of<proto::PoolSlotMsg>(can);
  };
  auto slots = flood(10);
  ASSERT_EQ(slots.size(), 10u) << "one slot a cycle";
  for (std::size_t i = 0; i < slots.size(); ++i) {
    EXPECT_EQ(slots[i].slot, i % 2) << "in turn, whatever the flood";
    if (slots[i].slot == 0) {
      EXPECT_EQ(slots[i].state, static_cast<std::uint8_t>(PoolError::kEmpty));
    } else {
      EXPECT_EQ(slots[i].role, proto::SlotRole::kActive);
      EXPECT_EQ(slots[i].state, static_cast<std::uint8_t>(PoolError::kOk));
      EXPECT_EQ(slots[i].pool_version, 0x10203u);
    }
  }
  // An upload into slot 0: its write makes the summary again (on the worker, with the write).
  const Pool second = make_pool(0x777, ramp_targets(0.7f, 0.002f));
  const auto second_record = fake_signed_record(second, kRobot);
  feed(begin_frame(second_record, kMe));
  feed_all(second_record);
  feed(end_frame(second_record));
  tick();
  ASSERT_TRUE(stored_ok());
  slots = flood(4);
  ASSERT_EQ(slots.size(), 4u);
  for (const auto& m : slots) {
    EXPECT_EQ(m.state, static_cast<std::uint8_t>(PoolError::kOk));
    EXPECT_EQ(m.pool_version, m.slot == 0 ? 0x777u : 0x10203u);
    EXPECT_EQ(m.pool_crc32, m.slot == 0 ? second.crc32 : pool.crc32);
    EXPECT_EQ(m.role, m.slot == 0 ? proto::SlotRole::kInactive : proto::SlotRole::kActive);
  }
}

// Through StrutNode: pool queries beyond kPoolQueryFramesPerCycle a cycle are refused and counted;
// the flood reads no slot and checks no signature in the steps; and a signed activation (a store
// change the upload server did not make) is reflected in the next answers.
TEST(StrutNodeUpload, APoolQueryFloodIsRateLimitedAndAnsweredFromTheSummary) {
  StrutBench b(kStrut);
  FakeVerifier verifier;
  b.node.set_pool_trust(&verifier, kRobot);
  const Pool pool = make_pool(78, ramp_targets(0.66f, 0.003f));
  const auto record = fake_signed_record(pool, kRobot);
  std::copy(record.begin(), record.end(), b.store.slots[0].begin());
  b.store.sizes[0] = record.size();
  ASSERT_TRUE(b.node.init());
  b.cycle(5);  // no goal: the board holds; the summary is made in the first step
  const auto flood = [&](int cycles) {
    const int reads = b.store.reads;
    const int checks = verifier.calls;
    const std::uint32_t refused = b.node.telemetry().pool_query_rate_refused;
    b.can.sent.clear();
    for (int c = 0; c < cycles; ++c) {
      for (int i = 0; i < 50; ++i)
        b.push_msg(proto::PoolQueryMsg{.session = kSession, .targets = kMe});
      b.cycle();
    }
    EXPECT_EQ(b.store.reads, reads) << "a query read the store in step()";
    EXPECT_EQ(verifier.calls, checks) << "a query checked a signature in step()";
    EXPECT_EQ(b.node.telemetry().pool_query_rate_refused - refused,
              static_cast<std::uint32_t>(cycles * (50 - kPoolQueryFramesPerCycle)));
    return sent_of<proto::PoolSlotMsg>(b.can);
  };
  auto slots = flood(20);
  ASSERT_EQ(slots.size(), 20u);
  for (const auto& m : slots) {
    if (m.slot != 0) continue;
    EXPECT_EQ(m.role, proto::SlotRole::kInactive);
    EXPECT_EQ(m.state, static_cast<std::uint8_t>(PoolError::kOk));
    EXPECT_EQ(m.pool_version, 78u);
  }
  b.push_signed({.command = command::Command::kActivate,
                 .targets = kMe,
                 .session = kSession,
                 .pool_version = pool.version,
                 .pool_crc32 = pool.crc32},
                kRobot);
  b.cycle(2);
  ASSERT_EQ(b.store.active, 0);
  ASSERT_EQ(b.node.telemetry().pool_version, 78u);
  b.cycle();  // the summary is made again
  slots = flood(4);
  ASSERT_EQ(slots.size(), 4u);
  for (const auto& m : slots) {
    if (m.slot == 0) {
      EXPECT_EQ(m.role, proto::SlotRole::kActive) << "after the activation";
    }
  }
}

}  // namespace
}  // namespace sb::fw::test
