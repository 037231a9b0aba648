// The e-stop semantics on one StrutNode (docs/ARCHITECTURE.md, "E-stop semantics"): a booting
// board holds until a cycle in which it hears the robot (a fresh peer, or alone a whole assert
// timeout of listening) with no fresh peer reporting the e-stop and no estop frame; a clear
// releases it at once and the peers' stale bits never hold it again; a repeating source latches it,
// keeps a clear refused, and is named in the heartbeat.
#include <gtest/gtest.h>

#include <vector>

#include "firmware/safety/estop_latch.hpp"
#include "tests/unit/fake_verifier.hpp"
#include "tests/unit/last_status.hpp"
#include "tests/unit/signed_commands.hpp"
#include "tests/unit/strut_bench.hpp"

namespace sb::fw::test {
namespace {

constexpr int kStrut = 2;
constexpr int kFace = 4;
constexpr std::uint8_t kSource = 42;

class EstopNode : public testing::Test {
 protected:
  void SetUp() override {
    b.node.set_pool_trust(&verifier, kRobotKey);
    b.node.set_firmware_version(0x1234);
    ASSERT_TRUE(b.node.init());
    // From the first cycle the board would roll: fresh contacts naming a face and a goal.
    b.set_contacts(topo::face_node_mask(kFace));
    b.set_goal(to_vec3f(topo::kFaceList[kFace].edge_outward_x6(0)));
  }
  // Runs n cycles; true when the commands stood still after the first (which may take the
  // drives' measured lengths, as entering any hold does).
  bool held_for(int n) {
    run();
    const auto before = b.commanded();
    for (int i = 1; i < n; ++i) {
      run();
      if (b.commanded() != before) return false;
    }
    return true;
  }
  bool moving() {
    const auto before = b.commanded();
    run(3);
    return b.commanded() != before;
  }
  void push_clear() {
    const command::SignedCommand c{.command = command::Command::kClearFaults,
                                   .targets = 0x3F,
                                   .session = proto::kHostNode,
                                   .counter = ++counter};
    for (const hal::CanFrame& f : fake_signed_command(c, kRobotKey)) b.push(f);
  }
  void push_estop() {
    b.push_msg(proto::EstopMsg{.stop = true, .sequence = seq++, .source_node = kSource});
  }
  // b.cycle(), keeping the heartbeats the board sends (the fake port's ring wraps).
  void run(int n = 1) {
    const std::uint16_t id = proto::message(proto::MsgId::kHeartbeat).can_id(kStrut);
    for (int i = 0; i < n; ++i) {
      const std::size_t before = b.can.sent_total;
      b.cycle();
      for (std::size_t k = b.can.sent.size() - (b.can.sent_total - before); k < b.can.sent.size();
           ++k) {
        proto::HeartbeatMsg m;
        if (b.can.sent[k].id == id && proto::decode(b.can.sent[k], m)) heartbeats.push_back(m);
      }
    }
  }

  StrutBench b{kStrut};
  const FakeVerifier verifier;
  const hal::PublicKey kRobotKey = fake_key(3);
  std::uint32_t counter = 0;
  std::uint8_t seq = 0;
  std::vector<proto::HeartbeatMsg> heartbeats;
};

TEST_F(EstopNode, ABootOnAClearRobotEndsTheHoldInTheFirstCycleThatHearsAPeer) {
  run();
  EXPECT_FALSE(b.node.telemetry().estop_boot_held) << "five fresh peers, none reports the e-stop";
  EXPECT_EQ(b.node.telemetry().estop_source, kEstopSourceNone);
  EXPECT_TRUE(moving());
}

TEST_F(EstopNode, ABoardAloneOnTheBusListensAWholeAssertTimeout) {
  for (int r = 0; r < topo::kRods; ++r) b.silence(r);
  run(kLoneBootHoldCycles - 1);
  EXPECT_TRUE(b.node.telemetry().estop_boot_held);
  EXPECT_EQ(b.node.telemetry().estop_source, kEstopSourceBootHold);
  EXPECT_EQ(b.node.telemetry().fault_word & kFaultEstop, 0)
      << "not the e-stop bit: six boards booting together must not hold each other";
  run();
  EXPECT_FALSE(b.node.telemetry().estop_boot_held);
}

TEST_F(EstopNode, ARestartedBoardStaysHeldWhileItsPeersReportTheEstopUntilTheClear) {
  b.peer_fault_word = kFaultEstop;  // the five others are latched
  EXPECT_TRUE(held_for(300));
  EXPECT_TRUE(b.node.telemetry().estop_boot_held);
  EXPECT_FALSE(b.node.telemetry().estop_latched);
  // The signed clear reaches all six in the same cycle; the peers' status frames of the next
  // cycle or two still carry the bit they published before it.
  push_clear();
  run();  // taken at the end of the cycle that completes it
  EXPECT_EQ(b.node.commands().stats().last_result, command::Result::kDone);
  run();
  EXPECT_FALSE(b.node.telemetry().estop_boot_held);
  EXPECT_TRUE(moving()) << "the peers' stale e-stop bits do not hold it again";
  b.peer_fault_word = 0;
  EXPECT_TRUE(moving());
}

TEST_F(EstopNode, ABoardThatMissedTheClearIsReleasedInTheFirstCycleNoPeerReportsTheEstop) {
  b.peer_fault_word = kFaultEstop;
  EXPECT_TRUE(held_for(100));
  b.peer_fault_word = 0;  // the others were cleared (this board did not hear the command)
  run();
  EXPECT_FALSE(b.node.telemetry().estop_boot_held);
  EXPECT_TRUE(moving());
}

TEST_F(EstopNode, AStalePeerReportingTheEstopDoesNotHoldABootingBoard) {
  b.peer_fault_word = kFaultEstop;
  run(50);
  ASSERT_TRUE(b.node.telemetry().estop_boot_held);
  // Strut 0 dies while latched, the others were cleared. Strut 0's last frame holds the board
  // while it is fresh (status_timeout_us, 50 ms), and not a cycle longer.
  b.peer_fault_word = 0;
  b.silence(0);
  run(5);
  EXPECT_TRUE(b.node.telemetry().estop_boot_held) << "50 ms old: fresh";
  run();
  EXPECT_FALSE(b.node.telemetry().estop_boot_held) << "60 ms old: stale";
}

TEST_F(EstopNode, ARepeatingSourceLatchesIsNamedAndKeepsTheClearRefused) {
  run();
  ASSERT_TRUE(moving());
  // The source repeats every 100 ms for 2 s.
  for (int i = 0; i < 20; ++i) {
    push_estop();
    EXPECT_TRUE(held_for(i == 0 ? 9 : 10));
    EXPECT_TRUE(b.node.telemetry().estop_latched);
    if (i == 10) push_clear();
  }
  EXPECT_EQ(b.node.commands().stats().clears_refused_estop, 1u);
  EXPECT_EQ(last_status(b).fault_word & kFaultEstop, kFaultEstop);
  EXPECT_EQ(b.node.telemetry().estop_source, kSource);
  ASSERT_FALSE(heartbeats.empty());
  EXPECT_EQ(heartbeats.back().estop_source, kSource);
  EXPECT_EQ(heartbeats.back().state, proto::NodeState::kEstopped);
  // It stops: 300 ms after its last frame a clear is refused, 10 ms later it is carried out.
  run(static_cast<int>(kEstopAssertTimeout_us / 10'000) - 10);
  push_clear();
  run();
  EXPECT_EQ(b.node.commands().stats().last_result, command::Result::kEstopAsserted);
  EXPECT_TRUE(b.node.telemetry().estop_latched);
  push_clear();
  run();
  EXPECT_EQ(b.node.commands().stats().last_result, command::Result::kDone);
  run();
  EXPECT_FALSE(b.node.telemetry().estop_latched);
  EXPECT_EQ(b.node.telemetry().estop_source, kEstopSourceNone);
  EXPECT_TRUE(moving());
  run(100);
  EXPECT_EQ(heartbeats.back().estop_source, kEstopSourceNone);
  EXPECT_EQ(heartbeats.back().state, proto::NodeState::kRunning);
}

TEST_F(EstopNode, AReleasedBoardIgnoresThePeersEstopBits) {
  run();
  ASSERT_TRUE(moving());
  b.peer_fault_word = kFaultEstop;
  EXPECT_TRUE(moving()) << "only a frame latches a running board";
  EXPECT_FALSE(b.node.telemetry().estop_latched);
}

}  // namespace
}  // namespace sb::fw::test
