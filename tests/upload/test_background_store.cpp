// The store writes out of the control step (hal/background_worker.hpp): with a worker that runs a
// job only when the test says so, step() returns at once, answers only after the job ended, lets
// nothing touch the store or the job's buffer meanwhile, and the upload and the commands never
// run two jobs at a time.
#include <gtest/gtest.h>

#include "firmware/command/command_server.hpp"
#include "firmware/upload/upload_server.hpp"
#include "tests/unit/fake_verifier.hpp"
#include "tests/unit/firmware_fakes.hpp"
#include "tests/unit/signed_commands.hpp"
#include "tests/unit/strut_bench.hpp"
#include "tests/upload/upload_frames.hpp"

namespace sb::fw::test {
namespace {

constexpr int kStrut = 1;
const hal::PublicKey kRobot = fake_key(1);

class BackgroundStore : public testing::Test {
 protected:
  BackgroundStore()
      : upload(kStrut, can, store, trust, RestLengthLimits{}, UploadConfig{}),
        commands(kStrut, can, store, trust, RestLengthLimits{}, CommandConfig{}, &entropy) {
    trust.verifier = &verifier;
    trust.robot_key = kRobot;
    upload.set_worker(worker);
    commands.set_worker(worker);
    tick();
    // The first step hands the pool_query summary of the (empty) store to the worker.
    worker.run_pending();
    tick();
    worker.started = 0;
  }
  void tick() {
    now += 10'000;
    upload.step(now, true);
    effect = commands.step(now, true, false);
  }
  void send_upload() {
    upload.on_frame(begin_frame(record, 0x3F), now);
    for (int s = 1; s <= upload_frames_for(record.size()); ++s) {
      upload.on_frame(data_frame(record, s, s % 16 == 0), now);
    }
    upload.on_frame(end_frame(record), now);
  }
  bool stored_acked() const {
    for (const auto& a : sent_of<proto::UploadAckMsg>(can)) {
      if (a.kind == static_cast<std::uint8_t>(upload::AckKind::kStored)) return true;
    }
    return false;
  }

  std::uint64_t now = 1'000'000;
  FakeCanPort can;
  FakeStore store;
  FakeEntropy entropy;
  FakeVerifier verifier;
  PoolTrust trust;
  ManualWorker worker;
  UploadServer upload;
  CommandServer commands;
  CommandEffect effect = CommandEffect::kNone;
  Pool pool = make_pool(31, ramp_targets(0.65f, 0.003f));
  std::array<std::uint8_t, kPoolRecordBytes> record = fake_signed_record(pool, kRobot);
};

TEST_F(BackgroundStore, TheUploadIsWrittenOnTheWorkerAndAnsweredAfterIt) {
  send_upload();
  tick();
  EXPECT_EQ(worker.started, 1);
  EXPECT_EQ(store.sizes[0], 0u) << "nothing written in the step";
  EXPECT_FALSE(stored_acked());
  // Meanwhile: the holder's new begin, its cancel and a pool query change nothing.
  upload.on_frame(begin_frame(record, 0x3F), now);
  proto::UploadCancelMsg cancel{.session = kSession, .targets = 0x3F};
  hal::CanFrame f;
  ASSERT_TRUE(proto::encode(cancel, f));
  upload.on_frame(f, now);
  ASSERT_TRUE(proto::encode(proto::PoolQueryMsg{.session = kSession, .targets = 0x3F}, f));
  upload.on_frame(f, now);
  tick();
  EXPECT_TRUE(sent_of<proto::PoolSlotMsg>(can).empty()) << "the store is the worker's";
  EXPECT_TRUE(upload.busy());
  worker.run_pending();
  EXPECT_EQ(store.sizes[0], record.size());
  EXPECT_FALSE(stored_acked()) << "answered by the next step";
  tick();
  EXPECT_TRUE(stored_acked());
  EXPECT_FALSE(upload.busy());
  tick();
  EXPECT_EQ(sent_of<proto::PoolSlotMsg>(can).size(), 1u) << "the deferred query is answered";
}

TEST_F(BackgroundStore, ThePoolQuerySummaryIsMadeOnTheWorkerNeverInTheStep) {
  ASSERT_TRUE(store.write(0, record));
  upload.store_changed();
  hal::CanFrame f;
  ASSERT_TRUE(proto::encode(proto::PoolQueryMsg{.session = kSession, .targets = 0x3F}, f));
  upload.on_frame(f, now);
  const int reads = store.reads;
  const int checks = verifier.calls;
  tick();
  tick();
  EXPECT_EQ(worker.started, 1);
  EXPECT_EQ(store.reads, reads) << "the step read a slot";
  EXPECT_EQ(verifier.calls, checks) << "the step checked a signature";
  EXPECT_TRUE(sent_of<proto::PoolSlotMsg>(can).empty()) << "no answer before the summary";
  worker.run_pending();
  EXPECT_EQ(store.reads, reads + hal::kPolicySlots);
  tick();
  const auto slots = sent_of<proto::PoolSlotMsg>(can);
  ASSERT_EQ(slots.size(), 1u);
  EXPECT_EQ(slots[0].pool_version, pool.version);
  EXPECT_EQ(slots[0].state, static_cast<std::uint8_t>(PoolError::kOk));
  EXPECT_EQ(store.reads, reads + hal::kPolicySlots) << "answered without reading the store";
}

TEST_F(BackgroundStore, ACommandWaitsForTheUploadsWriteThenRunsOnTheWorker) {
  ASSERT_TRUE(store.write(0, record));
  send_upload();  // into slot 1
  tick();
  ASSERT_EQ(worker.started, 1);
  commands.on_frame(challenge_query(0x3F), now);
  const command::SignedCommand activate = naming({.command = command::Command::kActivate,
                                                  .targets = 0x3F,
                                                  .session = kSession,
                                                  .pool_version = pool.version,
                                                  .pool_crc32 = pool.crc32},
                                                 kStrut, sent_challenge(can, kStrut));
  for (const hal::CanFrame& fr : fake_signed_command(activate, kRobot)) commands.on_frame(fr, now);
  tick();
  EXPECT_EQ(worker.started, 1) << "one job at a time";
  worker.run_pending();
  tick();  // the upload answers; the command's job starts
  EXPECT_EQ(worker.started, 2);
  EXPECT_EQ(effect, CommandEffect::kNone);
  EXPECT_EQ(store.active, -1);
  EXPECT_TRUE(sent_of<proto::CommandReplyMsg>(can).empty());
  worker.run_pending();
  EXPECT_EQ(store.active, 0);
  tick();
  EXPECT_EQ(effect, CommandEffect::kPoolChanged);
  EXPECT_EQ(commands.boot_pool().slot, 0);
  EXPECT_EQ(commands.boot_pool().record.pool.version, pool.version);
  const auto replies = sent_of<proto::CommandReplyMsg>(can);
  ASSERT_EQ(replies.size(), 1u);
  EXPECT_EQ(replies[0].result, static_cast<std::uint8_t>(command::Result::kDone));
}

}  // namespace
}  // namespace sb::fw::test
