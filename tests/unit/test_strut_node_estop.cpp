// The e-stop semantics on one StrutNode (docs/ARCHITECTURE.md, "E-stop semantics"): the latch is
// kept in the store and survives a restart; a booting board holds until a cycle in which it hears
// the robot (a fresh peer, or alone a whole assert timeout of listening) and latches on a peer's
// e-stop bit; a clear releases it once its record is written, unless a frame came after it was
// judged; a frame of the e-stop class that cannot be read latches; a repeating source latches it,
// keeps a clear refused, and is named in the heartbeat.
#include <gtest/gtest.h>

#include <string_view>
#include <vector>

#include "firmware/app/null_policy_store.hpp"

#include "firmware/safety/estop_latch.hpp"
#include "firmware/safety/safety_record.hpp"
#include "tests/unit/fake_verifier.hpp"
#include "tests/unit/last_status.hpp"
#include "tests/unit/signed_commands.hpp"
#include "tests/unit/strut_bench.hpp"

namespace sb::fw::test {
namespace {

constexpr int kStrut = 2;
constexpr int kFace = 4;
constexpr std::uint8_t kSource = 42;

// A clear faults to all six, signed with `key`, queued for the bench's board (after the
// challenge round's cycle).
void push_signed_clear(StrutBench& b, const hal::PublicKey& key) {
  b.push_signed(
      command::SignedCommand{
          .command = command::Command::kClearFaults, .targets = 0x3F, .session = proto::kHostNode},
      key);
}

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
  void push_clear() { push_signed_clear(b, kRobotKey); }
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

TEST_F(EstopNode, ABoardBootingIntoALatchedRobotLatchesUntilItsOwnClear) {
  b.peer_fault_word = kFaultEstop;  // the five others are latched
  EXPECT_TRUE(held_for(300));
  EXPECT_TRUE(b.node.telemetry().estop_latched);
  EXPECT_EQ(b.node.telemetry().estop_source, kEstopSourcePeer);
  b.peer_fault_word = 0;  // the others were cleared; this board did not hear the command
  EXPECT_TRUE(held_for(100)) << "a latch ends only with a signed clear";
  push_clear();
  run();  // taken at the end of the cycle that completes it
  EXPECT_EQ(b.node.commands().stats().last_result, command::Result::kDone);
  run();
  EXPECT_FALSE(b.node.telemetry().estop_latched);
  b.peer_fault_word = kFaultEstop;
  EXPECT_TRUE(moving()) << "the peers' stale e-stop bits do not hold it again";
}

TEST_F(EstopNode, ForgedStatusFramesCannotHideAPeersEstopBitFromABootingBoard) {
  // A forger sends every peer's status with the next sequence number and no e-stop bit right
  // after each real one, so the real frames look like repeats and are not taken.
  b.peer_fault_word = kFaultEstop;
  for (int c = 0; c < 50; ++c) {
    for (int r = 0; r < topo::kRods; ++r) {
      if (r == kStrut) continue;
      proto::StrutStatusMsg forged;
      forged.strut = r;
      forged.contact_valid = true;
      forged.drives_settled = true;
      forged.sequence = static_cast<std::uint8_t>(b.peer_sequence[static_cast<std::size_t>(r)] + 1);
      b.push_msg(forged);
    }
    run();
  }
  EXPECT_TRUE(b.node.telemetry().estop_latched);
  EXPECT_EQ(b.node.telemetry().estop_source, kEstopSourcePeer);
}

TEST_F(EstopNode, AStalePeerReportingTheEstopDoesNotLatchABootingBoard) {
  // A frame of strut 0's from before the clear waited 60 ms in the queue: stale when read.
  proto::StrutStatusMsg old;
  old.strut = 0;
  old.contact_valid = true;
  old.fault_word = kFaultEstop;
  old.sequence = 200;
  hal::CanFrame f;
  ASSERT_TRUE(proto::encode(old, f));
  f.timestamp_us = b.clock.now_us() + 10'000 - 60'000;
  b.push(f);
  run();
  EXPECT_FALSE(b.node.telemetry().estop_latched) << "60 ms old: stale";
  EXPECT_FALSE(b.node.telemetry().estop_boot_held);
  EXPECT_TRUE(moving());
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
  // It stops: 300 ms after its last frame a clear is refused, 10 ms later it is carried out (the
  // challenge round before each clear takes a cycle).
  run(static_cast<int>(kEstopAssertTimeout_us / 10'000) - 11);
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
// The record the store holds now.
EstopRecord stored_record(const FakeStore& store) {
  std::array<std::uint8_t, hal::kSafetyRecordMaxBytes> bytes{};
  const std::size_t n = store.read_safety_record(bytes);
  EstopRecord r{.latched = true, .source = 0};
  EXPECT_EQ(parse_safety_record(std::span<const std::uint8_t>(bytes.data(), n), r),
            SafetyState::kOk);
  return r;
}

TEST_F(EstopNode, ABlankStoreGetsItsRecordBeforeTheBoardRolls) {
  EXPECT_TRUE(b.store.blank());
  run();
  EXPECT_FALSE(b.store.blank());
  EXPECT_EQ(stored_record(b.store), (EstopRecord{.latched = false, .source = kEstopSourceNone}));
  EXPECT_TRUE(moving());
}

TEST_F(EstopNode, TheLatchIsStoredBeforeTheBoardCouldBeReleasedAndSurvivesARestart) {
  run();
  ASSERT_TRUE(moving());
  push_estop();
  run();
  EXPECT_EQ(stored_record(b.store), (EstopRecord{.latched = true, .source = kSource}));
  // The board restarts (a flash, a watchdog, a power cycle): a new node on the same store, with
  // the robot clear around it and no source repeating.
  for (int restart = 0; restart < 3; ++restart) {
    StrutBench again{kStrut};
    again.store = b.store;
    again.node.set_pool_trust(&verifier, kRobotKey);
    ASSERT_TRUE(again.node.init());
    again.set_contacts(topo::face_node_mask(kFace));
    again.set_goal(to_vec3f(topo::kFaceList[kFace].edge_outward_x6(0)));
    again.cycle();
    const auto first = again.commanded();
    again.cycle(300);
    EXPECT_EQ(again.commanded(), first) << "restart " << restart << ": it never moves";
    EXPECT_TRUE(again.node.telemetry().estop_latched);
    EXPECT_EQ(again.node.telemetry().estop_source, kSource) << "who stopped it is kept too";
    EXPECT_EQ(again.node.telemetry().safety_boot_state, SafetyState::kOk);
    b.store = again.store;
  }
}

TEST_F(EstopNode, AClearIsCarriedOutOnlyOnceTheStoreHoldsItAndSurvivesARestart) {
  push_estop();
  run(40);  // the source stops; 400 ms later it no longer asserts
  b.store.fail_safety = true;
  push_clear();
  run();
  EXPECT_EQ(b.node.commands().stats().last_result, command::Result::kStoreFailed);
  EXPECT_TRUE(b.node.telemetry().estop_latched) << "a clear the store cannot keep is none";
  b.store.fail_safety = false;
  push_clear();
  run();
  EXPECT_EQ(b.node.commands().stats().last_result, command::Result::kDone);
  run();
  EXPECT_FALSE(b.node.telemetry().estop_latched);
  EXPECT_EQ(stored_record(b.store).latched, false);
  EXPECT_TRUE(moving());
}

// The store's state at boot, and what the board then does (docs/ARCHITECTURE.md).
TEST(EstopNodeStore, LostOrUnwritableSafetyStateKeepsTheBoardStoppedUntilASignedClear) {
  struct Case {
    const char* what;
    bool blank;
    bool fail_writes;
    std::vector<std::uint8_t> record;  // empty: none
    SafetyState boot_state;
    bool clear_releases;
  };
  const SafetyRecordBytes good = serialize_safety_record({.latched = false, .source = 0xFF});
  SafetyRecordBytes flipped = good;
  flipped[9] ^= 0x01;
  const std::vector<Case> cases = {
      {"record missing from a store with history",
       false,
       false,
       {},
       SafetyState::kRecordMissing,
       true},
      {"record damaged",
       false,
       false,
       {flipped.begin(), flipped.end()},
       SafetyState::kRecordDamaged,
       true},
      {"record of the wrong size", false, false, {1, 2, 3}, SafetyState::kRecordDamaged, true},
      {"blank store that cannot be written", true, true, {}, SafetyState::kBlank, false},
      {"store with a good record that cannot be written",
       false,
       true,
       {good.begin(), good.end()},
       SafetyState::kOk,
       false},
  };
  const FakeVerifier verifier;
  const hal::PublicKey key = fake_key(3);
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    StrutBench b{kStrut};
    b.store.blank_store = c.blank;
    if (!c.record.empty()) {
      ASSERT_TRUE(b.store.safety.write(c.record));
    }
    b.node.set_pool_trust(&verifier, key);
    ASSERT_TRUE(b.node.init());
    b.store.fail_safety = c.fail_writes;
    b.set_contacts(topo::face_node_mask(kFace));
    b.set_goal(to_vec3f(topo::kFaceList[kFace].edge_outward_x6(0)));
    b.cycle();
    const auto first = b.commanded();
    b.cycle(200);
    EXPECT_EQ(b.node.telemetry().safety_boot_state, c.boot_state);
    EXPECT_EQ(b.commanded(), first) << "it never moves";
    EXPECT_EQ(b.node.telemetry().estop_source, kEstopSourceSafetyLost);
    EXPECT_EQ(b.node.telemetry().safety_write_failed, c.fail_writes);
    EXPECT_TRUE(b.node.telemetry().estop_latched);
    EXPECT_EQ(b.node.telemetry().fault_word & kFaultEstop, kFaultEstop) << "and says why";
    push_signed_clear(b, key);
    b.cycle(2);
    EXPECT_EQ(b.node.commands().stats().last_result,
              c.clear_releases ? command::Result::kDone : command::Result::kStoreFailed);
    EXPECT_EQ(b.node.telemetry().estop_latched, !c.clear_releases);
  }
}

TEST(EstopNodeStore, WithoutAStoreTheBoardStaysStoppedUnlessTheLatchMayBeVolatile) {
  for (const bool volatile_safety : {false, true}) {
    SCOPED_TRACE(volatile_safety ? "volatile" : "no store");
    app::NullPolicyStore store(volatile_safety);
    FakeClock clock;
    FakeCanPort can;
    can.clock = &clock;
    std::array<FakeDrive, 4> d{FakeDrive{clock}, FakeDrive{clock}, FakeDrive{clock},
                               FakeDrive{clock}};
    std::array<FakeEndcap, 2> e{};
    StrutNode node(kStrut,
                   StrutHardware{can, clock, {&d[0], &d[1], &d[2], &d[3]}, {&e[0], &e[1]}, store},
                   make_pool(7, ramp_targets(0.62f, 0.009f)));
    ASSERT_TRUE(node.init());
    clock.advance_us(10'000);
    node.step();
    EXPECT_EQ(node.telemetry().estop_latched, !volatile_safety);
    EXPECT_EQ(node.telemetry().estop_holds, true) << "alone on the bus: boot-held or latched";
  }
}

// Fail-safe: a frame of the e-stop class that cannot be read latches (and is counted); a readable
// frame with stop = 0 does nothing.
TEST_F(EstopNode, AFrameOfTheEstopClassThatCannotBeReadLatches) {
  struct Case {
    const char* what;
    std::uint16_t id;
    std::uint8_t dlc;
    std::array<std::uint8_t, 8> data;
    bool latches;
  };
  const Case cases[] = {
      {"a release request (stop = 0)", 0x000, 3, {0, 1, 10}, false},
      {"a stop", 0x000, 3, {1, 1, 10}, true},
      {"short", 0x000, 2, {1, 1}, true},
      {"empty", 0x000, 0, {}, true},
      {"source 251", 0x000, 3, {0, 1, 251}, true},
      {"source 254 (boot hold)", 0x000, 3, {0, 1, 254}, true},
      {"source 255 (none)", 0x000, 3, {0, 1, 255}, true},
      {"id 0x001", 0x001, 3, {1, 1, 10}, true},
      {"id 0x07F, stop = 0", 0x07F, 3, {0, 1, 10}, true},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    StrutBench bench{kStrut};
    ASSERT_TRUE(bench.node.init());
    bench.set_contacts(topo::face_node_mask(kFace));
    bench.set_goal(to_vec3f(topo::kFaceList[kFace].edge_outward_x6(0)));
    bench.cycle(2);
    hal::CanFrame f{.id = c.id, .dlc = c.dlc, .data = c.data};
    bench.push(f);
    bench.cycle();
    EXPECT_EQ(bench.node.telemetry().estop_latched, c.latches);
    if (c.latches && c.id != 0x000) {
      EXPECT_EQ(bench.node.telemetry().estop_source, kEstopSourceUnreadable);
    }
    const bool readable = std::string_view(c.what).starts_with("a ");
    EXPECT_EQ(bench.node.telemetry().estop_unreadable, readable ? 0u : 1u);
  }
}

TEST(EstopNodeWorker, AnEstopFrameWhileTheClearIsCarriedOutSurvivesIt) {
  StrutBench b{kStrut};
  ManualWorker worker;
  const FakeVerifier verifier;
  const hal::PublicKey key = fake_key(3);
  b.node.set_pool_trust(&verifier, key);
  b.node.set_background_worker(worker);
  ASSERT_TRUE(b.node.init());
  b.set_contacts(topo::face_node_mask(kFace));
  b.set_goal(to_vec3f(topo::kFaceList[kFace].edge_outward_x6(0)));
  const auto cycle_and_work = [&](int n) {
    for (int i = 0; i < n; ++i) {
      b.cycle();
      worker.run_pending();
    }
  };
  std::uint8_t seq = 0;
  cycle_and_work(3);
  b.push_msg(proto::EstopMsg{.stop = true, .sequence = seq++, .source_node = kSource});
  cycle_and_work(40);  // latched and stored; the source stops
  ASSERT_EQ(stored_record(b.store).latched, true);
  push_signed_clear(b, key);
  b.cycle();  // the clear is judged and handed to the worker
  ASSERT_TRUE(worker.pending());
  b.push_msg(proto::EstopMsg{.stop = true, .sequence = seq++, .source_node = kSource});
  b.cycle();  // an e-stop frame while the worker checks and stores the clear
  worker.run_pending();
  b.cycle();  // the clear's answer: done, but overtaken
  EXPECT_EQ(b.node.commands().stats().last_result, command::Result::kDone);
  EXPECT_TRUE(b.node.telemetry().estop_latched);
  EXPECT_EQ(b.node.telemetry().clears_overtaken, 1u);
  EXPECT_FALSE(stored_record(b.store).latched) << "the clear's record, for a cycle";
  cycle_and_work(2);
  EXPECT_TRUE(stored_record(b.store).latched) << "the latch is written again";
  EXPECT_TRUE(b.node.telemetry().estop_latched);
}

}  // namespace sb::fw::test
