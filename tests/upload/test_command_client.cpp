// The host's side of the signed commands (tools/upload/command_client.hpp) against six boards'
// CommandServers, without a bus: each board's challenge in one signed record; a lost reply is
// asked again and the board does nothing twice; a board silent to the query, without entropy or
// of another robot stops the command before anything is signed; forged challenge answers lock no
// board out; a rogue signer changes nothing.
#include <gtest/gtest.h>

#include <optional>

#include "firmware/command/command_server.hpp"
#include "firmware/protocol/bus_load.hpp"
#include "tests/unit/fake_verifier.hpp"
#include "tests/unit/firmware_fakes.hpp"
#include "tests/unit/signed_commands.hpp"
#include "tools/upload/command_client.hpp"

namespace sb::upload {
namespace {

using fw::command::Command;
using fw::command::Result;

const hal::PublicKey kRobot = fw::test::fake_key(1);

CommandSigner fake_signer(const hal::PublicKey& key) {
  return [key](std::span<const std::uint8_t> message) { return fw::test::fake_sign(message, key); };
}

struct Board {
  Board(int strut, const fw::PoolTrust& trust, const fw::CommandConfig& config = {})
      : entropy(static_cast<std::uint64_t>(strut) + 1),
        server(strut, can, store, trust, fw::RestLengthLimits{}, config, &entropy) {}
  fw::test::FakeCanPort can;
  fw::test::FakeStore store;
  fw::test::FakeEntropy entropy;
  fw::CommandServer server;
  int effects = 0;
  bool silent = false;   // hears nothing
  int drop_replies = 0;  // replies lost on the way back
};

class CommandClientTest : public testing::Test {
 protected:
  CommandClientTest() {
    trust.verifier = &verifier;
    trust.robot_key = kRobot;
    for (int s = 0; s < 6; ++s) boards[s].emplace(s, trust);
  }

  // Runs the client to the end: frames to every board, boards step, replies back.
  void run(CommandClient& client, bool start = true) {
    if (start) deliver(client.start(now));
    for (int round = 0; round < 200 && !client.done(); ++round) {
      now += 5'000;
      for (auto& b : boards) {
        if (b->server.step(now, true, false) != fw::CommandEffect::kNone) ++b->effects;
        for (std::size_t i = 0; i < b->can.sent.size(); ++i) {
          if (b->drop_replies > 0) {
            --b->drop_replies;
            continue;
          }
          ++wire_frames;
          wire_bits += fw::proto::worst_case_frame_bits(b->can.sent[i].dlc);
          deliver(client.on_frame(b->can.sent[i], now));
        }
        b->can.sent.clear();
      }
      deliver(client.poll(now));
    }
    ASSERT_TRUE(client.done());
  }
  void deliver(const std::vector<hal::CanFrame>& frames) {
    for (const hal::CanFrame& f : frames) {
      ++wire_frames;
      wire_bits += fw::proto::worst_case_frame_bits(f.dlc);
      for (auto& b : boards) {
        if (!b->silent) b->server.on_frame(f, now);
      }
    }
  }
  std::vector<int> all() const { return {0, 1, 2, 3, 4, 5}; }

  std::uint64_t now = 1'000'000;
  int wire_frames = 0;
  int wire_bits = 0;  // worst-case stuffing
  fw::test::FakeVerifier verifier;
  fw::PoolTrust trust;
  std::array<std::optional<Board>, 6> boards;
};

TEST_F(CommandClientTest, EveryBoardTakesTheCommandNamingItsChallenge) {
  CommandClient first(Command::kClearFaults, 0, 0, all(), fake_signer(kRobot));
  run(first);
  EXPECT_TRUE(first.all_done());
  EXPECT_EQ(first.robot_id(), fw::test::kTestRobot);
  for (auto& b : boards) EXPECT_EQ(b->effects, 1);
  for (const CommandBoardResult& r : first.results()) {
    EXPECT_NE(r.challenge, 0u);
    EXPECT_EQ(r.robot_id, fw::test::kTestRobot);
  }
  CommandClient second(Command::kClearFaults, 0, 0, {2, 3}, fake_signer(kRobot));
  run(second);
  EXPECT_TRUE(second.all_done());
  EXPECT_EQ(boards[0]->effects, 1) << "not addressed";
  EXPECT_EQ(boards[2]->effects, 2);
  EXPECT_NE(second.results()[0].challenge, first.results()[2].challenge) << "a new one";
  // 1 query, then begin, args, two challenges and ten signature parts, once each.
  EXPECT_EQ(second.frames_sent(), 1u + 2u + 2u + fw::command::kSignatureParts);
}

// A node without the key answers the query for a board before it does (answers are unsigned):
// the board calls the forged challenge stale, the host signs again with the real one, and
// nothing is kept anywhere that could lock the key holder out.
TEST_F(CommandClientTest, AForgedChallengeAnswerLocksNoBoardOut) {
  CommandClient c(Command::kClearFaults, 0, 0, all(), fake_signer(kRobot));
  std::vector<hal::CanFrame> query = c.start(now);
  hal::CanFrame f;
  ASSERT_TRUE(fw::proto::encode(
      fw::proto::CommandChallengeMsg{
          .strut = 2, .challenge = 0xFFFF'FFFF'FFFFull, .robot_id = fw::test::kTestRobot},
      f));
  deliver(c.on_frame(f, now));
  deliver(query);
  run(c, false);
  EXPECT_TRUE(c.all_done()) << describe(c.results()[2]);
  const CommandBoardResult& two = c.results()[2];
  EXPECT_TRUE(two.conflicting_answers) << "the real board answered too";
  EXPECT_NE(two.challenge, 0xFFFF'FFFF'FFFFull) << "signed again with the real one";
  EXPECT_NE(describe(two).find("forged"), std::string::npos) << describe(two);
  for (auto& b : boards) EXPECT_EQ(b->effects, 1);
  // Forged answers for all six before any board answers: the forged ones are signed first (the
  // real ones come after), called stale, and the real ones signed next.
  CommandClient six(Command::kClearFaults, 0, 0, all(), fake_signer(kRobot));
  query = six.start(now);
  for (int s = 0; s < 6; ++s) {
    ASSERT_TRUE(fw::proto::encode(
        fw::proto::CommandChallengeMsg{
            .strut = s, .challenge = 0xABC0u + static_cast<unsigned>(s), .robot_id = 1},
        f));
    deliver(six.on_frame(f, now));
  }
  deliver(query);
  run(six, false);
  EXPECT_TRUE(six.all_done());
  for (const CommandBoardResult& r : six.results()) {
    EXPECT_TRUE(r.conflicting_answers);
    EXPECT_NE(r.challenge, 0xABC0u + static_cast<unsigned>(r.strut));
  }
  for (auto& b : boards) EXPECT_EQ(b->effects, 2);
  // Forged answers that name another robot are not the robot commanded: dropped too.
  CommandClient robot(Command::kClearFaults, 0, 0, all(), fake_signer(kRobot));
  query = robot.start(now);
  ASSERT_TRUE(fw::proto::encode(
      fw::proto::CommandChallengeMsg{.strut = 4, .challenge = 77, .robot_id = 9}, f));
  deliver(robot.on_frame(f, now));
  deliver(query);
  run(robot, false);
  EXPECT_TRUE(robot.all_done());
  EXPECT_TRUE(robot.results()[4].conflicting_answers);
}

TEST_F(CommandClientTest, ABoardOfAnotherRobotStopsItBeforeAnythingIsSigned) {
  fw::CommandConfig other;
  other.robot_id = 2;
  boards[5].emplace(5, trust, other);
  int signed_count = 0;
  const CommandSigner counting = [&](std::span<const std::uint8_t> m) {
    ++signed_count;
    return fw::test::fake_sign(m, kRobot);
  };
  CommandClient c(Command::kClearFaults, 0, 0, all(), counting);
  run(c);
  EXPECT_FALSE(c.all_done());
  EXPECT_EQ(signed_count, 0);
  EXPECT_EQ(c.results()[5].outcome, CommandOutcome::kOtherRobot);
  EXPECT_NE(describe(c.results()[5]).find("robot 2"), std::string::npos);
  EXPECT_EQ(c.results()[0].outcome, CommandOutcome::kNotAsked);
  // The operator names robot 2: the five boards of robot 1 are not asked either.
  CommandClient two(Command::kClearFaults, 0, 0, all(), counting,
                    CommandClientConfig{.robot_id = 2});
  run(two);
  EXPECT_EQ(signed_count, 0);
  for (int s = 0; s < 5; ++s) EXPECT_EQ(two.results()[s].outcome, CommandOutcome::kOtherRobot);
  EXPECT_EQ(two.results()[5].outcome, CommandOutcome::kNotAsked);
  CommandClient only(Command::kClearFaults, 0, 0, {5}, counting,
                     CommandClientConfig{.robot_id = 2});
  run(only);
  EXPECT_TRUE(only.all_done());
  for (auto& b : boards) EXPECT_EQ(b->effects, b->server.stats().done > 0 ? 1 : 0);
}

TEST_F(CommandClientTest, ABoardWithoutEntropyStopsItBeforeAnythingIsSigned) {
  boards[1]->entropy.fail = true;
  CommandClient c(Command::kClearFaults, 0, 0, all(), fake_signer(kRobot));
  run(c);
  EXPECT_FALSE(c.all_done());
  EXPECT_EQ(c.results()[1].result, Result::kNoEntropy);
  EXPECT_NE(describe(c.results()[1]).find("cannot draw"), std::string::npos);
  EXPECT_EQ(c.results()[0].outcome, CommandOutcome::kNotAsked);
  for (auto& b : boards) EXPECT_EQ(b->effects, 0);
}

// The figure in docs/RESULTS.md: one command to six boards on a clean bus.
TEST_F(CommandClientTest, FramesAndBitsOfOneCommandToSixBoards) {
  CommandClient c(Command::kClearFaults, 0, 0, all(), fake_signer(kRobot));
  run(c);
  ASSERT_TRUE(c.all_done());
  // Query, six challenges, the command (begin, args, six nonces, ten parts), six replies.
  EXPECT_EQ(wire_frames, 1 + 6 + fw::command::kMaxCommandFrames + 6);
  EXPECT_EQ(wire_frames, 31);
  EXPECT_EQ(wire_bits, 4045) << "worst-case stuffed bits";
  std::printf("one signed command to six boards: %d frames, %d bits (worst-case stuffing)\n",
              wire_frames, wire_bits);
}

TEST_F(CommandClientTest, ALostReplyIsAskedAgainAndNothingHappensTwice) {
  boards[1]->drop_replies = 2;  // the challenge and the first command answer
  CommandClient c(Command::kClearFaults, 0, 0, all(), fake_signer(kRobot));
  run(c);
  EXPECT_TRUE(c.all_done());
  EXPECT_EQ(boards[1]->effects, 1);
  EXPECT_GE(c.results()[1].retries, 2);
}

TEST_F(CommandClientTest, ABoardSilentToTheQueryStopsItBeforeAnythingIsSigned) {
  boards[5]->silent = true;
  int signed_count = 0;
  CommandClient c(Command::kClearFaults, 0, 0, all(), [&](std::span<const std::uint8_t> m) {
    ++signed_count;
    return fw::test::fake_sign(m, kRobot);
  });
  run(c);
  EXPECT_FALSE(c.all_done());
  EXPECT_EQ(signed_count, 0);
  EXPECT_EQ(c.results()[5].outcome, CommandOutcome::kTimedOut);
  EXPECT_EQ(c.results()[0].outcome, CommandOutcome::kNotAsked);
  for (auto& b : boards) EXPECT_EQ(b->effects, 0);
}

TEST_F(CommandClientTest, ABoardSilentToTheCommandTimesOutAndTheOthersAreDone) {
  CommandClient c(Command::kClearFaults, 0, 0, all(), fake_signer(kRobot));
  // Silent from the command on: it answered the query.
  deliver(c.start(now));
  boards[3]->silent = true;
  for (auto& b : boards) {
    for (std::size_t i = 0; i < b->can.sent.size(); ++i) deliver(c.on_frame(b->can.sent[i], now));
    b->can.sent.clear();
  }
  run(c, false);
  EXPECT_EQ(c.results()[3].outcome, CommandOutcome::kTimedOut);
  EXPECT_EQ(describe(c.results()[3]), "timed out");
  for (int s : {0, 1, 2, 4, 5}) EXPECT_TRUE(c.results()[s].done()) << s;
}

TEST_F(CommandClientTest, ARogueSignerIsRefusedEverywhere) {
  CommandClient c(Command::kBuiltin, 0, 0, all(), fake_signer(fw::test::fake_key(2)));
  run(c);
  for (const CommandBoardResult& r : c.results()) {
    EXPECT_EQ(r.result, Result::kBadSignature);
    EXPECT_EQ(describe(r), "refused: bad_signature");
  }
  for (auto& b : boards) EXPECT_EQ(b->effects, 0);
  // Nothing was used up: the key holder's next command goes through.
  CommandClient after(Command::kClearFaults, 0, 0, all(), fake_signer(kRobot));
  run(after);
  EXPECT_TRUE(after.all_done());
}

}  // namespace
}  // namespace sb::upload
