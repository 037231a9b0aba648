// The board's side of the signed commands (firmware/command/command_server.hpp) without a bus:
// activation only of a held, valid pool of the named version and CRC; roll back and built-in;
// clear faults; a replayed sequence (also after a reboot), a foreign key, a partial command, a
// second host and a rolling robot never change anything.
#include <gtest/gtest.h>

#include "firmware/command/command_server.hpp"
#include "tests/unit/fake_verifier.hpp"
#include "tests/unit/firmware_fakes.hpp"
#include "tests/unit/last_status.hpp"
#include "tests/unit/signed_commands.hpp"
#include "tests/unit/strut_bench.hpp"
#include "tests/upload/upload_frames.hpp"

namespace sb::fw::test {
namespace {

using command::Command;
using command::Result;
using command::SignedCommand;

constexpr int kStrut = 3;
constexpr std::uint8_t kAll = 0x3F;
const hal::PublicKey kRobot = fake_key(1);
const hal::PublicKey kStranger = fake_key(3);

class CommandServerTest : public testing::Test {
 protected:
  CommandServerTest() {
    trust.verifier = &verifier;
    trust.robot_key = kRobot;
    server.emplace(kStrut, can, store, trust, RestLengthLimits{}, CommandConfig{});
  }

  // A pool version v written (signed by `key`) into `slot`.
  Pool put_pool(int slot, std::uint32_t version, const hal::PublicKey& key = kRobot) {
    const Pool p = make_pool(version, ramp_targets(0.7f, 0.001f * static_cast<float>(slot + 1)));
    const auto rec = fake_signed_record(p, key);
    EXPECT_TRUE(store.write(slot, rec));
    return p;
  }
  SignedCommand cmd(Command c, std::uint32_t counter, const Pool& p = Pool{},
                    std::uint8_t targets = kAll, int session = kSession) const {
    return SignedCommand{.command = c,
                         .targets = targets,
                         .session = static_cast<std::uint8_t>(session),
                         .counter = counter,
                         .pool_version = p.version,
                         .pool_crc32 = p.crc32};
  }
  // Sends every frame of the command (signed by `key`), then one step.
  CommandEffect send(const SignedCommand& c, const hal::PublicKey& key = kRobot,
                     bool holding = true) {
    for (const hal::CanFrame& f : fake_signed_command(c, key)) {
      EXPECT_TRUE(server->on_frame(f, now));
    }
    return tick(holding);
  }
  CommandEffect tick(bool holding = true, std::uint64_t dt_us = 10'000) {
    now += dt_us;
    return server->step(now, holding, estop_asserted);
  }
  std::vector<proto::CommandReplyMsg> replies() const {
    return sent_of<proto::CommandReplyMsg>(can);
  }
  Result last_result() const {
    const auto r = replies();
    return r.empty() ? Result::kNone : static_cast<Result>(r.back().result);
  }

  std::uint64_t now = 1'000'000;
  bool estop_asserted = false;  // what the node says of its stop sources
  FakeVerifier verifier;
  PoolTrust trust;
  FakeCanPort can;
  FakeStore store;
  std::optional<CommandServer> server;
};

TEST_F(CommandServerTest, QueryAnswersTheKeptCounterUnsigned) {
  store.counter = 41;
  proto::CommandBeginMsg q{.session = kSession,
                           .command = static_cast<std::uint8_t>(Command::kQueryCounter),
                           .targets = 1u << kStrut};
  hal::CanFrame f;
  ASSERT_TRUE(proto::encode(q, f));
  server->on_frame(f, now);
  ASSERT_EQ(replies().size(), 1u);
  EXPECT_EQ(replies()[0].strut, kStrut);
  EXPECT_EQ(replies()[0].result, static_cast<std::uint8_t>(Result::kCounter));
  EXPECT_EQ(replies()[0].counter, 41u);
  q.targets = kAll & ~(1u << kStrut);
  ASSERT_TRUE(proto::encode(q, f));
  server->on_frame(f, now);
  EXPECT_EQ(replies().size(), 1u) << "a board not addressed stays silent";
  EXPECT_EQ(verifier.calls, 0);
}

TEST_F(CommandServerTest, ActivatesTheHeldPoolOfTheNamedVersionAndCrc) {
  put_pool(0, 10);
  const Pool p = put_pool(1, 11);
  EXPECT_EQ(send(cmd(Command::kActivate, 1, p)), CommandEffect::kPoolChanged);
  EXPECT_EQ(last_result(), Result::kDone);
  EXPECT_EQ(replies().back().detail, 1);
  EXPECT_EQ(replies().back().counter, 1u);
  EXPECT_EQ(store.active, 1);
  EXPECT_EQ(store.counter, 1u) << "kept in the store, so it survives a reboot";
  // Again, with a new counter: it already runs it; nothing changes.
  EXPECT_EQ(send(cmd(Command::kActivate, 2, p)), CommandEffect::kNone);
  EXPECT_EQ(last_result(), Result::kDone);
  EXPECT_EQ(replies().back().detail, 0);
}

TEST_F(CommandServerTest, AnotherVersionOrCrcOrAnInvalidSlotIsNotHeld) {
  const Pool p = put_pool(0, 10);
  Pool wrong_crc = p;
  wrong_crc.crc32 ^= 1;
  Pool wrong_version = p;
  wrong_version.version = 11;
  EXPECT_EQ(send(cmd(Command::kActivate, 1, wrong_crc)), CommandEffect::kNone);
  EXPECT_EQ(last_result(), Result::kNotHeld);
  EXPECT_EQ(send(cmd(Command::kActivate, 2, wrong_version)), CommandEffect::kNone);
  EXPECT_EQ(last_result(), Result::kNotHeld);
  // The right version and CRC, but signed by a key the board does not trust: not a pool it runs.
  const Pool foreign = put_pool(1, 12, kStranger);
  EXPECT_EQ(send(cmd(Command::kActivate, 3, foreign)), CommandEffect::kNone);
  EXPECT_EQ(last_result(), Result::kNotHeld);
  EXPECT_EQ(store.active, -1);
  EXPECT_EQ(store.counter, 3u) << "each was signed, so each counter is used up";
}

TEST_F(CommandServerTest, AReplayedSequenceIsRefusedAlsoAfterAReboot) {
  const Pool p = put_pool(0, 10);
  put_pool(1, 11);
  const SignedCommand first = cmd(Command::kActivate, 7, p);
  EXPECT_EQ(send(first), CommandEffect::kPoolChanged);
  store.activate(1);  // the operator moved on
  // The host's repeat (its reply was lost): the same answer, nothing done again.
  EXPECT_EQ(send(first), CommandEffect::kNone);
  EXPECT_EQ(last_result(), Result::kDone);
  EXPECT_EQ(store.active, 1);
  // After a reboot the server remembers nothing but the store's counter.
  server.emplace(kStrut, can, store, trust, RestLengthLimits{}, CommandConfig{});
  EXPECT_EQ(send(first), CommandEffect::kNone);
  EXPECT_EQ(last_result(), Result::kReplayed);
  EXPECT_EQ(replies().back().counter, 7u) << "a replayed answer names the counter held";
  EXPECT_EQ(store.active, 1);
  // Both sides of the bound: the held counter is refused, one above it taken.
  EXPECT_EQ(send(cmd(Command::kActivate, 7, p)), CommandEffect::kNone);
  EXPECT_EQ(last_result(), Result::kReplayed);
  EXPECT_EQ(send(cmd(Command::kActivate, 8, p)), CommandEffect::kPoolChanged);
  EXPECT_EQ(store.active, 0);
}

// A counter more than kMaxCounterStep above the one held is refused and nothing of it kept, so a
// forged answer to a counter query cannot lead the host to sign one that uses the board's
// counters up (0xFFFFFFFF would leave nothing to accept, ever).
TEST_F(CommandServerTest, ACounterFarAboveTheHeldOneIsRefusedAndNotKept) {
  store.counter = 5;
  for (const std::uint32_t far : {0xFFFFFFFFu, 5u + command::kMaxCounterStep + 1u}) {
    send(cmd(Command::kClearFaults, far));
    EXPECT_EQ(last_result(), Result::kCounterJump) << far;
    EXPECT_EQ(replies().back().counter, 5u) << "it names the counter held";
    EXPECT_EQ(store.counter, 5u) << far;
  }
  EXPECT_EQ(send(cmd(Command::kClearFaults, 5u + command::kMaxCounterStep)),
            CommandEffect::kClearFaults)
      << "at the bound: taken";
  EXPECT_EQ(store.counter, 5u + command::kMaxCounterStep);
}

TEST_F(CommandServerTest, ARogueKeyChangesNothingAndUsesUpNoCounter) {
  const Pool p = put_pool(0, 10);
  EXPECT_EQ(send(cmd(Command::kActivate, 100, p), kStranger), CommandEffect::kNone);
  EXPECT_EQ(last_result(), Result::kBadSignature);
  EXPECT_EQ(send(cmd(Command::kClearFaults, 101), kStranger), CommandEffect::kNone);
  EXPECT_EQ(last_result(), Result::kBadSignature);
  EXPECT_EQ(store.active, -1);
  EXPECT_EQ(store.counter, 0u) << "a rogue cannot raise the counter and lock the host out";
  // A signature of one command does not cover another (a changed target set, here).
  auto frames = fake_signed_command(cmd(Command::kClearFaults, 5, Pool{}, 1u << kStrut), kRobot);
  proto::CommandBeginMsg b;
  ASSERT_TRUE(proto::decode(frames[0], b));
  b.targets = kAll;
  ASSERT_TRUE(proto::encode(b, frames[0]));
  for (const hal::CanFrame& f : frames) server->on_frame(f, now);
  EXPECT_EQ(tick(), CommandEffect::kNone);
  EXPECT_EQ(last_result(), Result::kBadSignature);
  EXPECT_EQ(send(cmd(Command::kClearFaults, 5)), CommandEffect::kClearFaults);
}

TEST_F(CommandServerTest, RotatedKeySignsToo) {
  trust.has_rotated_key = true;
  trust.rotated.key = kStranger;
  EXPECT_EQ(send(cmd(Command::kClearFaults, 1), kStranger), CommandEffect::kClearFaults);
}

TEST_F(CommandServerTest, NoPoolChangeWhileRollingAndTheCounterIsUsedUp) {
  const Pool p = put_pool(0, 10);
  const SignedCommand c = cmd(Command::kActivate, 1, p);
  EXPECT_EQ(send(c, kRobot, false), CommandEffect::kNone);
  EXPECT_EQ(last_result(), Result::kRolling);
  EXPECT_EQ(store.active, -1);
  server.emplace(kStrut, can, store, trust, RestLengthLimits{}, CommandConfig{});
  EXPECT_EQ(send(c), CommandEffect::kNone) << "recorded while rolling, replayed while holding";
  EXPECT_EQ(last_result(), Result::kReplayed);
  EXPECT_EQ(send(cmd(Command::kClearFaults, 2), kRobot, false), CommandEffect::kClearFaults)
      << "clear faults does not wait for the robot to hold";
}

TEST_F(CommandServerTest, ClearFaultsIsRefusedWhileAStopSourceAssertsWithItsOwnReason) {
  estop_asserted = true;
  const SignedCommand c = cmd(Command::kClearFaults, 1);
  EXPECT_EQ(send(c), CommandEffect::kNone);
  EXPECT_EQ(last_result(), Result::kEstopAsserted);
  EXPECT_EQ(server->stats().clears_refused_estop, 1u);
  EXPECT_EQ(server->stats().refused, 1u);
  EXPECT_EQ(store.counter, 1u) << "kept: the refused clear cannot be replayed once it would act";
  // Other commands are not held back by an asserting source.
  const Pool p = put_pool(0, 10);
  EXPECT_EQ(send(cmd(Command::kActivate, 2, p)), CommandEffect::kPoolChanged);
  estop_asserted = false;
  server.emplace(kStrut, can, store, trust, RestLengthLimits{}, CommandConfig{});
  EXPECT_EQ(send(c), CommandEffect::kNone) << "the refused clear, replayed after the source ended";
  EXPECT_EQ(last_result(), Result::kReplayed);
  EXPECT_EQ(send(cmd(Command::kClearFaults, 3)), CommandEffect::kClearFaults);
  EXPECT_EQ(server->stats().clears_refused_estop, 0u);
}

TEST_F(CommandServerTest, RollBackAndBuiltin) {
  put_pool(0, 10);
  put_pool(1, 11);
  store.activate(0);
  store.activate(1);  // order 1 0
  EXPECT_EQ(send(cmd(Command::kRollBack, 1)), CommandEffect::kPoolChanged);
  EXPECT_EQ(store.active, 0);
  EXPECT_EQ(store.previous, 1);
  EXPECT_EQ(send(cmd(Command::kBuiltin, 2)), CommandEffect::kPoolChanged);
  EXPECT_EQ(store.active, -1);
  EXPECT_EQ(send(cmd(Command::kBuiltin, 3)), CommandEffect::kNone);
  EXPECT_EQ(last_result(), Result::kDone);
  EXPECT_EQ(replies().back().detail, 0) << "already on the built-in pool";
  EXPECT_EQ(send(cmd(Command::kRollBack, 4)), CommandEffect::kNone);
  EXPECT_EQ(last_result(), Result::kNotHeld) << "nothing before the built-in pool";
  store.activate(0);  // order 0: the first activation; before it, the built-in pool
  EXPECT_EQ(send(cmd(Command::kRollBack, 5)), CommandEffect::kPoolChanged);
  EXPECT_EQ(store.active, -1);
  // A previous slot whose record no longer checks out is not rolled back to.
  store.activate(0);
  store.activate(1);
  store.slots[0][60] ^= 0x01;
  EXPECT_EQ(send(cmd(Command::kRollBack, 6)), CommandEffect::kNone);
  EXPECT_EQ(last_result(), Result::kNotHeld);
  EXPECT_EQ(store.active, 1);
}

TEST_F(CommandServerTest, StoreThatCannotKeepTheCounterRefusesAll) {
  const Pool p = put_pool(0, 10);
  store.fail_counter = true;
  EXPECT_EQ(send(cmd(Command::kActivate, 1, p)), CommandEffect::kNone);
  EXPECT_EQ(last_result(), Result::kStoreFailed);
  EXPECT_EQ(send(cmd(Command::kClearFaults, 2)), CommandEffect::kNone);
  EXPECT_EQ(last_result(), Result::kStoreFailed);
  EXPECT_EQ(store.active, -1);
}

TEST_F(CommandServerTest, PartialCommandsTimeOutAtTheBound) {
  const auto frames = fake_signed_command(cmd(Command::kClearFaults, 1), kRobot);
  for (std::size_t i = 0; i + 1 < frames.size(); ++i) server->on_frame(frames[i], now);
  const std::uint64_t t0 = now;
  EXPECT_EQ(tick(true, CommandConfig{}.frame_timeout_us), CommandEffect::kNone);
  EXPECT_TRUE(server->busy()) << "at the bound it still waits";
  EXPECT_TRUE(replies().empty());
  EXPECT_EQ(tick(true, 1), CommandEffect::kNone);
  EXPECT_EQ(now - t0, CommandConfig{}.frame_timeout_us + 1);
  EXPECT_FALSE(server->busy());
  EXPECT_EQ(last_result(), Result::kTimeout);
  // The missing part alone does not complete anything.
  server->on_frame(frames.back(), now);
  EXPECT_EQ(tick(), CommandEffect::kNone);
  EXPECT_EQ(store.counter, 0u);
}

TEST_F(CommandServerTest, PartsInAnyOrderAndASecondHostIsBusy) {
  auto frames = fake_signed_command(cmd(Command::kClearFaults, 1), kRobot);
  server->on_frame(frames[0], now);
  for (std::size_t i = frames.size() - 1; i >= 1; --i) {
    if (i == 5) {
      for (const hal::CanFrame& f :
           fake_signed_command(cmd(Command::kClearFaults, 9, Pool{}, kAll, 4), kRobot)) {
        server->on_frame(f, now);
      }
    }
    server->on_frame(frames[i], now);
  }
  ASSERT_FALSE(replies().empty());
  EXPECT_EQ(replies()[0].session, 4);
  EXPECT_EQ(replies()[0].result, static_cast<std::uint8_t>(Result::kBusy));
  EXPECT_EQ(replies()[0].detail, kSession) << "busy names the holder";
  EXPECT_EQ(tick(), CommandEffect::kClearFaults);
  EXPECT_EQ(store.counter, 1u);
}

TEST_F(CommandServerTest, UnknownCommandIsRefused) {
  proto::CommandBeginMsg b{.session = kSession, .command = 77, .targets = kAll, .counter = 3};
  hal::CanFrame f;
  ASSERT_TRUE(proto::encode(b, f));
  server->on_frame(f, now);
  EXPECT_EQ(last_result(), Result::kBadCommand);
  EXPECT_FALSE(server->busy());
}

// A host frame of class 9 as its fields say (decoded and encoded again, padding cleared).
hal::CanFrame normalised(const hal::CanFrame& f) {
  hal::CanFrame out;
  proto::CommandBeginMsg b;
  proto::CommandArgsMsg a;
  proto::CommandSignatureMsg g;
  if (proto::decode(f, b)) proto::encode(b, out);
  if (proto::decode(f, a)) proto::encode(a, out);
  if (proto::decode(f, g)) {
    // The last part carries 64 - 9 * 7 = 1 byte; the rest of it is padding.
    const std::size_t used = hal::kSignatureBytes - static_cast<std::size_t>(g.part) * 7u;
    for (std::size_t i = used; i < g.data.size(); ++i) g.data[i] = 0;
    proto::encode(g, out);
  }
  return out;
}

// Random class-9 frames, and genuine commands with one byte changed, interleaved with steps: no
// frame sequence without the key changes the store or asks the node for anything.
TEST_F(CommandServerTest, RandomAndAlteredFramesNeverAct) {
  const Pool p = put_pool(0, 10);
  std::uint32_t rng = 12345;
  const auto next = [&rng] {
    rng = rng * 1664525u + 1013904223u;
    return rng >> 24;
  };
  int effects = 0;
  for (int round = 0; round < 20'000; ++round) {
    if (next() % 4 == 0) {
      // A counter of its own: no two genuine commands are alike, so parts of one never complete
      // another.
      auto frames = fake_signed_command(
          cmd(Command::kActivate, static_cast<std::uint32_t>(round + 1), p), kRobot);
      hal::CanFrame& victim = frames[next() % frames.size()];
      const hal::CanFrame original = victim;
      const std::uint32_t at = next() % (victim.dlc > 0 ? victim.dlc : 1u);
      victim.data[at] = static_cast<std::uint8_t>(victim.data[at] ^ (1u + next() % 255));
      // A flip in unused bits (begin's above the 6 target bits, the last signature part's padding)
      // alters nothing.
      if (normalised(victim) == normalised(original)) continue;
      for (const hal::CanFrame& f : frames) server->on_frame(f, now);
    } else {
      hal::CanFrame f;
      f.id = static_cast<std::uint16_t>(0x480 + next() % 0x80);
      f.dlc = static_cast<std::uint8_t>(next() % 9);
      for (std::uint8_t& b : f.data) b = static_cast<std::uint8_t>(next());
      server->on_frame(f, now);
    }
    if (tick(next() % 2 == 0, 1'000 * (next() % 600)) != CommandEffect::kNone) ++effects;
  }
  EXPECT_EQ(effects, 0);
  EXPECT_EQ(store.active, -1);
  EXPECT_EQ(store.counter, 0u);
  EXPECT_GT(verifier.calls, 200) << "altered commands reached the signature check";
}

// Through StrutNode: an activated pool runs from the next cycle and the status frame says so; a
// rolling robot keeps its pool.
class NodeActivation : public testing::Test {
 protected:
  NodeActivation() {
    b.node.set_pool_trust(&verifier, kRobot);
    stored = make_pool(20, ramp_targets(0.75f, 0.0005f));
    const auto rec = fake_signed_record(stored, kRobot);
    b.store.write(0, rec);
  }
  void push(const SignedCommand& c) {
    for (const hal::CanFrame& f : fake_signed_command(c, kRobot)) b.push(f);
  }
  SignedCommand activate(std::uint32_t counter) const {
    return SignedCommand{.command = Command::kActivate,
                         .targets = kAll,
                         .session = kSession,
                         .counter = counter,
                         .pool_version = stored.version,
                         .pool_crc32 = stored.crc32};
  }
  FakeVerifier verifier;
  StrutBench b{kStrut};
  Pool stored{};
};

TEST_F(NodeActivation, AHoldingBoardRunsTheActivatedPoolAtOnce) {
  ASSERT_TRUE(b.node.init());
  b.cycle(3);  // no goal: it holds
  EXPECT_EQ(b.node.active_pool().version, 7u);
  push(activate(1));
  b.cycle(2);
  EXPECT_EQ(b.node.commands().stats().last_result, Result::kDone);
  EXPECT_EQ(b.node.active_pool().version, 20u);
  EXPECT_EQ(b.node.active_pool().crc32, stored.crc32);
  EXPECT_EQ(b.node.telemetry().pool_source, PoolSource::kStore);
  EXPECT_EQ(last_status(b).pool_version, 20);
  EXPECT_EQ(last_status(b).pool_crc8, stored.crc32 & 0xFFu);
  push(SignedCommand{
      .command = Command::kBuiltin, .targets = kAll, .session = kSession, .counter = 2});
  b.cycle(2);
  EXPECT_EQ(b.node.active_pool().version, 7u);
  EXPECT_EQ(b.node.telemetry().pool_source, PoolSource::kBuiltIn);
}

TEST_F(NodeActivation, ARollingBoardRefusesAndKeepsItsPool) {
  ASSERT_TRUE(b.node.init());
  const int face = 4;
  b.set_contacts(topo::face_node_mask(face));
  b.set_goal(to_vec3f(topo::kFaceList[face].edge_outward_x6(0)));
  b.cycle(10);
  ASSERT_EQ(b.node.telemetry().fault_word, 0) << "rolling";
  push(activate(1));
  b.cycle(2);
  EXPECT_EQ(b.node.commands().stats().last_result, Result::kRolling);
  EXPECT_EQ(b.node.active_pool().version, 7u);
  EXPECT_EQ(b.store.active, -1);
}

}  // namespace
}  // namespace sb::fw::test
