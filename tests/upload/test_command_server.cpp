// The board's side of the signed commands (firmware/command/command_server.hpp) without a bus:
// challenges (drawn, kept while live, used up by a verified command only); activation only of a
// held, valid pool of the named version and CRC; roll back and built-in; clear faults; a recorded
// command (also after a reboot, on another robot, on a board that missed it), a foreign key, a
// partial command, a second host and a rolling robot never change anything.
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
constexpr std::uint32_t kLifetime_us = CommandConfig{}.challenge_lifetime_us;

class CommandServerTest : public testing::Test {
 protected:
  CommandServerTest() {
    trust.verifier = &verifier;
    trust.robot_key = kRobot;
    reboot();
  }
  // A restart: the server keeps nothing but what the store holds.
  void reboot(const CommandConfig& config = {}) {
    server.emplace(kStrut, can, store, trust, RestLengthLimits{}, config, &entropy);
  }

  // A pool version v written (signed by `key`) into `slot`.
  Pool put_pool(int slot, std::uint32_t version, const hal::PublicKey& key = kRobot) {
    const Pool p = make_pool(version, ramp_targets(0.7f, 0.001f * static_cast<float>(slot + 1)));
    const auto rec = fake_signed_record(p, key);
    EXPECT_TRUE(store.write(slot, rec));
    return p;
  }
  // Asks for the board's challenge as a host does; 0 when it gave none.
  std::uint64_t query(int session = kSession) {
    const std::size_t before = can.sent_total;
    server->on_frame(challenge_query(1u << kStrut, session), now);
    return can.sent_total > before ? sent_challenge(can, kStrut) : 0;
  }
  // A command naming `challenge` for this board.
  SignedCommand cmd_with(std::uint64_t challenge, Command c, const Pool& p = Pool{},
                         std::uint8_t targets = kAll, int session = kSession) const {
    return naming(SignedCommand{.command = c,
                                .targets = targets,
                                .session = static_cast<std::uint8_t>(session),
                                .pool_version = p.version,
                                .pool_crc32 = p.crc32},
                  kStrut, challenge);
  }
  // A command naming the board's challenge, asked for now.
  SignedCommand cmd(Command c, const Pool& p = Pool{}, std::uint8_t targets = kAll,
                    int session = kSession) {
    return cmd_with(query(session), c, p, targets, session);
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
  FakeEntropy entropy;
  std::optional<CommandServer> server;
};

TEST_F(CommandServerTest, AQueryDrawsAChallengeThatStaysWhileLiveUnsigned) {
  const std::uint64_t c = query();
  ASSERT_NE(c, 0u);
  EXPECT_EQ(c & ~command::kChallengeMask, 0u) << "48 bits";
  const auto answers = sent_of<proto::CommandChallengeMsg>(can);
  ASSERT_EQ(answers.size(), 1u);
  EXPECT_EQ(answers[0].strut, kStrut);
  EXPECT_EQ(answers[0].robot_id, kTestRobot);
  EXPECT_TRUE(replies().empty()) << "the answer is command_challenge, not a reply";
  // Asked again (by this host, another, or a flood): the same one, no new draw.
  now += kLifetime_us;
  for (int i = 0; i < 100; ++i) EXPECT_EQ(query(i % 16), c);
  EXPECT_EQ(entropy.fills, 1);
  EXPECT_EQ(server->stats().challenges_drawn, 1u);
  // Past its lifetime a new one is drawn.
  now += 1;
  const std::uint64_t next = query();
  EXPECT_NE(next, c);
  EXPECT_EQ(entropy.fills, 2);
  // A board not addressed stays silent.
  const std::size_t sent = can.sent_total;
  server->on_frame(challenge_query(kAll & ~(1u << kStrut)), now);
  EXPECT_EQ(can.sent_total, sent);
  EXPECT_EQ(verifier.calls, 0);
}

TEST_F(CommandServerTest, WithoutEntropyTheBoardTakesNoCommand) {
  entropy.fail = true;
  EXPECT_EQ(query(), 0u);
  EXPECT_EQ(last_result(), Result::kNoEntropy);
  EXPECT_EQ(send(cmd_with(0, Command::kClearFaults)), CommandEffect::kNone);
  EXPECT_EQ(last_result(), Result::kStaleChallenge) << "no challenge is held";
  // A board given no entropy source at all.
  server.emplace(kStrut, can, store, trust, RestLengthLimits{}, CommandConfig{}, nullptr);
  EXPECT_EQ(query(), 0u);
  EXPECT_EQ(last_result(), Result::kNoEntropy);
  EXPECT_EQ(verifier.calls, 0);
}

TEST_F(CommandServerTest, ActivatesTheHeldPoolOfTheNamedVersionAndCrc) {
  put_pool(0, 10);
  const Pool p = put_pool(1, 11);
  const SignedCommand c = cmd(Command::kActivate, p);
  EXPECT_EQ(send(c), CommandEffect::kPoolChanged);
  EXPECT_EQ(last_result(), Result::kDone);
  EXPECT_EQ(replies().back().detail, 1);
  EXPECT_EQ(replies().back().challenge_tag, static_cast<std::uint32_t>(c.challenges[kStrut]));
  EXPECT_EQ(store.active, 1);
  // Again, with a new challenge: it already runs it; nothing changes.
  EXPECT_EQ(send(cmd(Command::kActivate, p)), CommandEffect::kNone);
  EXPECT_EQ(last_result(), Result::kDone);
  EXPECT_EQ(replies().back().detail, 0);
}

TEST_F(CommandServerTest, AnotherVersionOrCrcOrAnInvalidSlotIsNotHeld) {
  const Pool p = put_pool(0, 10);
  Pool wrong_crc = p;
  wrong_crc.crc32 ^= 1;
  Pool wrong_version = p;
  wrong_version.version = 11;
  EXPECT_EQ(send(cmd(Command::kActivate, wrong_crc)), CommandEffect::kNone);
  EXPECT_EQ(last_result(), Result::kNotHeld);
  EXPECT_EQ(send(cmd(Command::kActivate, wrong_version)), CommandEffect::kNone);
  EXPECT_EQ(last_result(), Result::kNotHeld);
  // The right version and CRC, but signed by a key the board does not trust: not a pool it runs.
  const Pool foreign = put_pool(1, 12, kStranger);
  EXPECT_EQ(send(cmd(Command::kActivate, foreign)), CommandEffect::kNone);
  EXPECT_EQ(last_result(), Result::kNotHeld);
  EXPECT_EQ(store.active, -1);
  EXPECT_EQ(server->stats().challenges_drawn, 3u) << "each was signed: each challenge used up";
}

TEST_F(CommandServerTest, ARecordedCommandIsStaleOnceUsedAlsoAfterAReboot) {
  const Pool p = put_pool(0, 10);
  put_pool(1, 11);
  const SignedCommand first = cmd(Command::kActivate, p);
  EXPECT_EQ(send(first), CommandEffect::kPoolChanged);
  store.activate(1);  // the operator moved on
  // The host's repeat (its reply was lost): the same answer, nothing done again.
  EXPECT_EQ(send(first), CommandEffect::kNone);
  EXPECT_EQ(last_result(), Result::kDone);
  EXPECT_EQ(store.active, 1);
  // After a reboot the board holds no challenge: the record names one that is gone.
  reboot();
  EXPECT_EQ(send(first), CommandEffect::kNone);
  EXPECT_EQ(last_result(), Result::kStaleChallenge);
  // Nor does it name the board's new one.
  EXPECT_NE(query(), first.challenges[kStrut]);
  EXPECT_EQ(send(first), CommandEffect::kNone);
  EXPECT_EQ(last_result(), Result::kStaleChallenge);
  EXPECT_EQ(store.active, 1);
  EXPECT_EQ(server->stats().stale_challenges, 2u);
  // Even when the store is wiped (nothing of the freshness lives there).
  store = FakeStore{};
  put_pool(0, 10);
  reboot();
  EXPECT_EQ(send(first), CommandEffect::kNone);
  EXPECT_EQ(last_result(), Result::kStaleChallenge);
  EXPECT_EQ(store.active, -1);
  EXPECT_EQ(send(cmd(Command::kActivate, p)), CommandEffect::kPoolChanged);
}

// A robot whose boards trust the same key (a lab's test key, say): a command made for one is
// refused by the other, even where both boards held the same challenge.
TEST_F(CommandServerTest, ACommandForAnotherRobotIsRefused) {
  const std::uint64_t c = query();
  SignedCommand other = cmd_with(c, Command::kClearFaults);
  other.robot_id = 2;
  EXPECT_EQ(send(other), CommandEffect::kNone);
  EXPECT_EQ(last_result(), Result::kWrongRobot);
  // Its frames with the begin frame's robot id changed to this robot: the signature is over 2.
  auto frames = fake_signed_command(other, kRobot);
  proto::CommandBeginMsg b;
  ASSERT_TRUE(proto::decode(frames[0], b));
  b.robot_id = kTestRobot;
  ASSERT_TRUE(proto::encode(b, frames[0]));
  for (const hal::CanFrame& f : frames) server->on_frame(f, now);
  EXPECT_EQ(tick(), CommandEffect::kNone);
  EXPECT_EQ(last_result(), Result::kBadSignature);
  EXPECT_EQ(query(), c) << "neither used the challenge up";
  EXPECT_EQ(send(cmd_with(c, Command::kClearFaults)), CommandEffect::kClearFaults);
  // The board of robot 2 takes robot 2's.
  CommandConfig two;
  two.robot_id = 2;
  reboot(two);
  other.challenges[kStrut] = query();
  EXPECT_EQ(sent_of<proto::CommandChallengeMsg>(can).back().robot_id, 2);
  EXPECT_EQ(send(other), CommandEffect::kClearFaults);
}

// The record names each target's challenge: frames recorded for a board that missed them are
// stale by the time they could be replayed, and a record made for another board is refused.
TEST_F(CommandServerTest, ABoardThatMissedACommandRefusesItOnceItsChallengeIsGone) {
  const std::uint64_t c = query();
  const SignedCommand missed = cmd_with(c, Command::kClearFaults);
  // Within the lifetime it is the command the host meant for this board: taken.
  now += kLifetime_us - 10'000;
  EXPECT_EQ(send(missed), CommandEffect::kClearFaults);
  // Past the lifetime it is not, even if nothing else used the challenge up.
  const SignedCommand late = cmd(Command::kClearFaults);
  now += kLifetime_us;
  EXPECT_EQ(send(late), CommandEffect::kNone);
  EXPECT_EQ(last_result(), Result::kStaleChallenge);
  // A record naming another board's challenge in this board's place.
  SignedCommand swapped = cmd(Command::kClearFaults);
  std::swap(swapped.challenges[kStrut], swapped.challenges[0]);
  EXPECT_EQ(send(swapped), CommandEffect::kNone);
  EXPECT_EQ(last_result(), Result::kStaleChallenge);
}

TEST_F(CommandServerTest, ARogueKeyChangesNothingAndUsesUpNoChallenge) {
  const Pool p = put_pool(0, 10);
  const std::uint64_t c = query();
  EXPECT_EQ(send(cmd_with(c, Command::kActivate, p), kStranger), CommandEffect::kNone);
  EXPECT_EQ(last_result(), Result::kBadSignature);
  EXPECT_EQ(send(cmd_with(c, Command::kClearFaults), kStranger), CommandEffect::kNone);
  EXPECT_EQ(last_result(), Result::kBadSignature);
  EXPECT_EQ(store.active, -1);
  EXPECT_EQ(query(), c) << "a rogue cannot use up the key holder's challenge";
  // A signature of one command does not cover another (a changed target set, here).
  auto frames =
      fake_signed_command(cmd_with(c, Command::kClearFaults, Pool{}, 1u << kStrut), kRobot);
  proto::CommandBeginMsg b;
  ASSERT_TRUE(proto::decode(frames[0], b));
  b.targets = 1u << kStrut | 1u;
  ASSERT_TRUE(proto::encode(b, frames[0]));
  for (const hal::CanFrame& f : frames) server->on_frame(f, now);
  server->on_frame(fake_signed_command(cmd_with(c, Command::kClearFaults), kRobot)[2], now);  // 0's
  EXPECT_EQ(tick(), CommandEffect::kNone);
  EXPECT_EQ(last_result(), Result::kBadSignature);
  EXPECT_EQ(send(cmd_with(c, Command::kClearFaults)), CommandEffect::kClearFaults);
}

TEST_F(CommandServerTest, RotatedKeySignsToo) {
  trust.has_rotated_key = true;
  trust.rotated.key = kStranger;
  EXPECT_EQ(send(cmd(Command::kClearFaults), kStranger), CommandEffect::kClearFaults);
}

TEST_F(CommandServerTest, NoPoolChangeWhileRollingAndTheChallengeIsUsedUp) {
  const Pool p = put_pool(0, 10);
  const SignedCommand c = cmd(Command::kActivate, p);
  EXPECT_EQ(send(c, kRobot, false), CommandEffect::kNone);
  EXPECT_EQ(last_result(), Result::kRolling);
  EXPECT_EQ(store.active, -1);
  reboot();
  EXPECT_EQ(send(c), CommandEffect::kNone) << "recorded while rolling, replayed while holding";
  EXPECT_EQ(last_result(), Result::kStaleChallenge);
  EXPECT_EQ(send(cmd(Command::kClearFaults), kRobot, false), CommandEffect::kClearFaults)
      << "clear faults does not wait for the robot to hold";
}

TEST_F(CommandServerTest, ClearFaultsIsRefusedWhileAStopSourceAssertsWithItsOwnReason) {
  estop_asserted = true;
  const SignedCommand c = cmd(Command::kClearFaults);
  EXPECT_EQ(send(c), CommandEffect::kNone);
  EXPECT_EQ(last_result(), Result::kEstopAsserted);
  EXPECT_EQ(server->stats().clears_refused_estop, 1u);
  EXPECT_EQ(server->stats().refused, 1u);
  // Other commands are not held back by an asserting source.
  const Pool p = put_pool(0, 10);
  EXPECT_EQ(send(cmd(Command::kActivate, p)), CommandEffect::kPoolChanged);
  estop_asserted = false;
  reboot();
  EXPECT_EQ(send(c), CommandEffect::kNone) << "the refused clear, replayed after the source ended";
  EXPECT_EQ(last_result(), Result::kStaleChallenge);
  EXPECT_EQ(send(cmd(Command::kClearFaults)), CommandEffect::kClearFaults);
  EXPECT_EQ(server->stats().clears_refused_estop, 0u);
}

TEST_F(CommandServerTest, RollBackAndBuiltin) {
  put_pool(0, 10);
  put_pool(1, 11);
  store.activate(0);
  store.activate(1);  // order 1 0
  EXPECT_EQ(send(cmd(Command::kRollBack)), CommandEffect::kPoolChanged);
  EXPECT_EQ(store.active, 0);
  EXPECT_EQ(store.previous, 1);
  EXPECT_EQ(send(cmd(Command::kBuiltin)), CommandEffect::kPoolChanged);
  EXPECT_EQ(store.active, -1);
  EXPECT_EQ(send(cmd(Command::kBuiltin)), CommandEffect::kNone);
  EXPECT_EQ(last_result(), Result::kDone);
  EXPECT_EQ(replies().back().detail, 0) << "already on the built-in pool";
  EXPECT_EQ(send(cmd(Command::kRollBack)), CommandEffect::kNone);
  EXPECT_EQ(last_result(), Result::kNotHeld) << "nothing before the built-in pool";
  store.activate(0);  // order 0: the first activation; before it, the built-in pool
  EXPECT_EQ(send(cmd(Command::kRollBack)), CommandEffect::kPoolChanged);
  EXPECT_EQ(store.active, -1);
  // A previous slot whose record no longer checks out is not rolled back to.
  store.activate(0);
  store.activate(1);
  store.slots[0][60] ^= 0x01;
  EXPECT_EQ(send(cmd(Command::kRollBack)), CommandEffect::kNone);
  EXPECT_EQ(last_result(), Result::kNotHeld);
  EXPECT_EQ(store.active, 1);
}

TEST_F(CommandServerTest, AClearTheStoreCannotKeepIsRefused) {
  store.fail_safety = true;
  EXPECT_EQ(send(cmd(Command::kClearFaults)), CommandEffect::kNone);
  EXPECT_EQ(last_result(), Result::kStoreFailed);
  store.fail_safety = false;
  EXPECT_EQ(send(cmd(Command::kClearFaults)), CommandEffect::kClearFaults);
}

TEST_F(CommandServerTest, PartialCommandsTimeOutAtTheBound) {
  const auto frames = fake_signed_command(cmd(Command::kClearFaults), kRobot);
  // Every frame but one target's challenge.
  for (std::size_t i = 0; i < frames.size(); ++i) {
    if (i != 3) server->on_frame(frames[i], now);
  }
  const std::uint64_t t0 = now;
  EXPECT_EQ(tick(true, CommandConfig{}.frame_timeout_us), CommandEffect::kNone);
  EXPECT_TRUE(server->busy()) << "at the bound it still waits";
  EXPECT_TRUE(replies().empty());
  EXPECT_EQ(tick(true, 1), CommandEffect::kNone);
  EXPECT_EQ(now - t0, CommandConfig{}.frame_timeout_us + 1);
  EXPECT_FALSE(server->busy());
  EXPECT_EQ(last_result(), Result::kTimeout);
  // The missing part alone does not complete anything.
  server->on_frame(frames[3], now);
  EXPECT_EQ(tick(), CommandEffect::kNone);
  EXPECT_EQ(verifier.calls, 0);
}

// Two hosts at once, their frames interleaved and each in any order: each session has its own
// buffer; the first complete one uses the challenge up, the other is stale and asks again.
TEST_F(CommandServerTest, TwoHostsInterleavedNeitherWaitsAndOneChallengeActsOnce) {
  const std::uint64_t c = query();
  const auto ten = fake_signed_command(cmd_with(c, Command::kClearFaults), kRobot);
  const auto four =
      fake_signed_command(cmd_with(c, Command::kClearFaults, Pool{}, kAll, 4), kRobot);
  ASSERT_EQ(ten.size(), four.size());
  server->on_frame(ten[0], now);
  server->on_frame(four[0], now);
  for (std::size_t i = ten.size() - 1; i >= 1; --i) {
    server->on_frame(four[i], now);
    server->on_frame(ten[i], now);
  }
  EXPECT_TRUE(replies().empty()) << "nobody is told busy";
  EXPECT_EQ(tick(), CommandEffect::kClearFaults);
  EXPECT_EQ(tick(), CommandEffect::kNone);
  ASSERT_EQ(replies().size(), 2u);
  EXPECT_EQ(replies()[0].result, static_cast<std::uint8_t>(Result::kDone));
  EXPECT_EQ(replies()[1].result, static_cast<std::uint8_t>(Result::kStaleChallenge));
  EXPECT_NE(replies()[0].session, replies()[1].session);
  EXPECT_FALSE(server->busy());
}

// A node without the key that opens a command on another session every cycle, or floods its own
// with parts: the key holder's command completes and is carried out all the same.
TEST_F(CommandServerTest, AForgerHoldingASessionDoesNotKeepTheKeyHolderOut) {
  const std::uint64_t c = query();
  const auto genuine = fake_signed_command(cmd_with(c, Command::kClearFaults), kRobot);
  const auto forged =
      fake_signed_command(cmd_with(c, Command::kClearFaults, Pool{}, kAll, 12), kStranger);
  for (int round = 0; round < 50; ++round) {
    for (const hal::CanFrame& f : forged) {
      if (&f != &forged.back()) server->on_frame(f, now);  // never complete
    }
    EXPECT_EQ(tick(), CommandEffect::kNone);
  }
  EXPECT_TRUE(server->busy()) << "the forger's session is open";
  for (const hal::CanFrame& f : forged) server->on_frame(f, now);  // one complete forgery
  for (const hal::CanFrame& f : genuine) server->on_frame(f, now);
  CommandEffect e = tick();
  if (e == CommandEffect::kNone) e = tick();
  EXPECT_EQ(e, CommandEffect::kClearFaults);
  EXPECT_EQ(server->stats().done, 1u);
}

TEST_F(CommandServerTest, UnknownCommandIsRefused) {
  proto::CommandBeginMsg b{
      .session = kSession, .command = 77, .targets = kAll, .robot_id = kTestRobot};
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
  proto::CommandNonceMsg n;
  proto::CommandSignatureMsg g;
  if (proto::decode(f, b)) proto::encode(b, out);
  if (proto::decode(f, a)) proto::encode(a, out);
  if (proto::decode(f, n)) proto::encode(n, out);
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
      // Whatever a previous round left half received is dropped first: unused, the challenge
      // stays, so genuine commands repeat, and the parts of two copies of one genuine command
      // make that command (which then rightly acts). Each altered copy alone must not.
      tick(true, CommandConfig{}.frame_timeout_us + 1);
      auto frames = fake_signed_command(cmd(Command::kActivate, p), kRobot);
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
    if (tick(next() % 2 == 0, std::uint64_t{1'000} * (next() % 600)) != CommandEffect::kNone) {
      ++effects;
    }
  }
  EXPECT_EQ(effects, 0);
  EXPECT_EQ(store.active, -1);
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
  void push(const SignedCommand& c) { b.push_signed(c, kRobot); }
  SignedCommand activate() const {
    return SignedCommand{.command = Command::kActivate,
                         .targets = kAll,
                         .session = kSession,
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
  push(activate());
  b.cycle(2);
  EXPECT_EQ(b.node.commands().stats().last_result, Result::kDone);
  EXPECT_EQ(b.node.active_pool().version, 20u);
  EXPECT_EQ(b.node.active_pool().crc32, stored.crc32);
  EXPECT_EQ(b.node.telemetry().pool_source, PoolSource::kStore);
  EXPECT_EQ(last_status(b).pool_version, 20);
  EXPECT_EQ(last_status(b).pool_crc8, stored.crc32 & 0xFFu);
  push(SignedCommand{.command = Command::kBuiltin, .targets = kAll, .session = kSession});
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
  push(activate());
  b.cycle(2);
  EXPECT_EQ(b.node.commands().stats().last_result, Result::kRolling);
  EXPECT_EQ(b.node.active_pool().version, 7u);
  EXPECT_EQ(b.store.active, -1);
}

}  // namespace
}  // namespace sb::fw::test
