// The host's side of the signed commands (tools/upload/command_client.hpp) against six boards'
// CommandServers, without a bus: the counter is one above the highest any board holds; a lost
// reply is asked again and the board does nothing twice; a board silent to the counter query
// stops the command before anything is signed; a rogue signer changes nothing.
#include <gtest/gtest.h>

#include <optional>

#include "firmware/command/command_server.hpp"
#include "firmware/protocol/bus_load.hpp"
#include "tests/unit/fake_verifier.hpp"
#include "tests/unit/firmware_fakes.hpp"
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
  explicit Board(int strut, const fw::PoolTrust& trust)
      : server(strut, can, store, trust, fw::RestLengthLimits{}, fw::CommandConfig{}) {}
  fw::test::FakeCanPort can;
  fw::test::FakeStore store;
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

TEST_F(CommandClientTest, EveryBoardTakesOneCounterAboveTheHighest) {
  boards[4]->store.counter = 50;
  CommandClient first(Command::kClearFaults, 0, 0, all(), fake_signer(kRobot));
  run(first);
  EXPECT_TRUE(first.all_done());
  EXPECT_EQ(first.counter(), 51u);
  for (auto& b : boards) {
    EXPECT_EQ(b->store.counter, 51u);
    EXPECT_EQ(b->effects, 1);
  }
  CommandClient second(Command::kClearFaults, 0, 0, {2, 3}, fake_signer(kRobot));
  run(second);
  EXPECT_TRUE(second.all_done());
  EXPECT_EQ(second.counter(), 52u);
  EXPECT_EQ(boards[0]->effects, 1) << "not addressed";
  EXPECT_EQ(boards[2]->effects, 2);
  // 1 query, then the 12 frames of the command, once each.
  EXPECT_EQ(second.frames_sent(), 1u + fw::command::kCommandFrames);
}

// A node without the key answers the counter query for a board before it does (answers are
// unsigned). Near the counters' end the host signs nothing; a high but not final forgery is
// signed, refused by the board and kept by none; either way the next command goes through.
TEST_F(CommandClientTest, AForgedCounterAnswerLocksNoBoardOut) {
  for (const std::uint32_t forged : {0xFFFFFFFEu, 4'000'000u}) {
    CommandClient c(Command::kClearFaults, 0, 0, all(), fake_signer(kRobot));
    std::vector<hal::CanFrame> query = c.start(now);
    deliver(query);
    hal::CanFrame f;
    ASSERT_TRUE(fw::proto::encode(
        fw::proto::CommandReplyMsg{.strut = 2,
                                   .session = static_cast<std::uint8_t>(fw::proto::kHostNode),
                                   .command = static_cast<std::uint8_t>(Command::kQueryCounter),
                                   .result = static_cast<std::uint8_t>(Result::kCounter),
                                   .counter = forged},
        f));
    deliver(c.on_frame(f, now));
    run(c, false);
    EXPECT_FALSE(c.all_done()) << forged;
    const CommandBoardResult& two = c.results()[2];
    EXPECT_TRUE(two.conflicting_answers) << "the real board answered too";
    if (forged >= fw::command::kLastCounter) {
      EXPECT_EQ(two.outcome, CommandOutcome::kCounterExhausted);
      EXPECT_NE(describe(two).find("near its end"), std::string::npos) << describe(two);
    } else {
      EXPECT_EQ(two.result, Result::kCounterJump) << describe(two);
    }
    for (auto& b : boards) EXPECT_EQ(b->store.counter, 0u) << "no board keeps a counter";
  }
  CommandClient after(Command::kClearFaults, 0, 0, all(), fake_signer(kRobot));
  run(after);
  EXPECT_TRUE(after.all_done());
  EXPECT_EQ(after.counter(), 1u);
}

// The figure in docs/RESULTS.md: one command to six boards on a clean bus.
TEST_F(CommandClientTest, FramesAndBitsOfOneCommandToSixBoards) {
  CommandClient c(Command::kClearFaults, 0, 0, all(), fake_signer(kRobot));
  run(c);
  ASSERT_TRUE(c.all_done());
  // Query, six counters, 12 command frames, six replies.
  EXPECT_EQ(wire_frames, 1 + 6 + fw::command::kCommandFrames + 6);
  EXPECT_EQ(wire_frames, 25);
  EXPECT_EQ(wire_bits, 3335) << "worst-case stuffed bits";
  std::printf("one signed command to six boards: %d frames, %d bits (worst-case stuffing)\n",
              wire_frames, wire_bits);
}

TEST_F(CommandClientTest, ALostReplyIsAskedAgainAndNothingHappensTwice) {
  boards[1]->drop_replies = 2;  // the counter answer and the first command answer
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
  for (auto& b : boards) EXPECT_EQ(b->store.counter, 0u);
}

}  // namespace
}  // namespace sb::upload
