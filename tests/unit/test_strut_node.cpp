// Proves one StrutNode on fakes: from the bus's contact bits and goal it commands the pooled
// targets of its own muscles; it rolls on with one strut's contacts stale while the known bits
// name the face (and says so); it holds when they do not, on two stale struts, unknown state,
// missing goal or feedback and e-stop, says why in its status frame, and falls back to the
// built-in pool on a corrupt store.
#include <gtest/gtest.h>

#include <set>
#include <vector>

#include "firmware/control/agents.hpp"
#include "firmware/protocol/signal_codec.hpp"
#include "tests/unit/fake_verifier.hpp"
#include "tests/unit/last_status.hpp"
#include "tests/unit/signed_commands.hpp"
#include "tests/unit/strut_bench.hpp"

namespace sb::fw::test {
namespace {

constexpr int kSettleCycles = 150;  // enough to slew across the whole 0.5 m range at 5 mm/cycle

Vec3f edge_goal(int face, int slot) {
  return to_vec3f(topo::kFaceList[face].edge_outward_x6(slot));
}

void expect_commands_near(const std::array<float, 4>& got, const std::array<float, 4>& want) {
  for (int k = 0; k < 4; ++k) EXPECT_NEAR(got[k], want[k], 1e-6f) << "muscle " << k;
}

TEST(StrutNode, CommandsThePooledTargetsForEveryStrutAndFlopState) {
  for (int strut = 0; strut < topo::kRods; ++strut) {
    for (int s = 0; s < pool::kFlopStates; ++s) {
      const pool::FlopState st = pool::kFlopStateList[s];
      StrutBench b(strut);
      ASSERT_TRUE(b.node.init());
      b.set_contacts(topo::face_node_mask(st.face));
      b.set_goal(edge_goal(st.face, st.edge_slot));
      b.cycle(kSettleCycles);
      const StrutTelemetry& t = b.node.telemetry();
      ASSERT_EQ(t.face.face, st.face);
      ASSERT_EQ(t.flop_state, s);
      EXPECT_EQ(t.fault_word, 0) << "strut " << strut << " state " << s;
      const StrutTargets want = strut_targets_m(b.node.active_pool(), s, strut, RestLengthLimits{});
      expect_commands_near(b.commanded(), want);
      const proto::StrutStatusMsg status = last_status(b);
      EXPECT_EQ(status.face, st.face);
      EXPECT_EQ(status.flop_state, s);
      EXPECT_EQ(status.fault_word, 0);
      EXPECT_EQ(t.cycle_count, static_cast<std::uint32_t>(kSettleCycles));
    }
  }
}

TEST(StrutNode, StatusFrameCarriesOwnContactsSequenceAndPoolIdentity) {
  StrutBench b(3);
  ASSERT_TRUE(b.node.init());
  b.set_contacts(1u << 7);  // node 7 = strut 3's high endcap
  b.cycle();
  proto::StrutStatusMsg s = last_status(b);
  EXPECT_EQ(s.strut, 3);
  EXPECT_FALSE(s.contact_lo);
  EXPECT_TRUE(s.contact_hi);
  EXPECT_TRUE(s.contact_valid);
  EXPECT_EQ(s.pool_version, 7);
  EXPECT_EQ(s.pool_crc8, b.node.active_pool().crc32 & 0xFF);
  EXPECT_EQ(s.face, proto::kUnknown8);
  const std::uint8_t seq = s.sequence;
  b.cycle();
  EXPECT_EQ(last_status(b).sequence, static_cast<std::uint8_t>(seq + 1));
  EXPECT_EQ(b.can.sent_total, 2u) << "exactly one frame per cycle";
  // A sensor that misses readings keeps its last valid one for sensor_timeout_us, then is a fault.
  b.endcaps[0].valid = false;
  const std::uint32_t hold_cycles = FirmwareConfig{}.sensor_timeout_us / 10'000;
  for (std::uint32_t k = 1; k <= hold_cycles; ++k) {
    b.cycle();
    EXPECT_TRUE(last_status(b).contact_valid) << "missed reading " << k;
    EXPECT_TRUE(last_status(b).contact_hi);
    EXPECT_FALSE(b.node.telemetry().fault_word & kFaultSensorInvalid);
  }
  b.cycle();
  EXPECT_FALSE(last_status(b).contact_valid);
  EXPECT_TRUE(b.node.telemetry().fault_word & kFaultSensorInvalid);
}

class RollingNode : public testing::Test {
 protected:
  void SetUp() override {
    b.node.set_pool_trust(&verifier, kRobotKey);
    ASSERT_TRUE(b.node.init());
    b.set_contacts(topo::face_node_mask(kFace));
    b.set_goal(edge_goal(kFace, 0));
    b.cycle(10);  // rolling, mid-slew
    ASSERT_EQ(b.node.telemetry().fault_word, 0);
    ASSERT_FALSE(b.node.telemetry().commands.rest_length_m == moved_to_target());
  }
  StrutTargets moved_to_target() const {
    return strut_targets_m(b.node.active_pool(), b.node.telemetry().flop_state, kStrut, {});
  }
  // Runs n cycles and checks that no command changes.
  void expect_held(int n, std::uint8_t fault_bit) {
    const auto held = b.commanded();
    for (int i = 0; i < n; ++i) {
      b.cycle();
      expect_commands_near(b.commanded(), held);
      ASSERT_TRUE(b.node.telemetry().fault_word & fault_bit);
      ASSERT_TRUE(last_status(b).fault_word & fault_bit);
    }
  }
  void expect_moving() {
    const auto before = b.commanded();
    b.cycle(3);
    EXPECT_NE(b.commanded(), before);
  }

  // A clear faults command for `targets`, signed by `key`.
  void push_clear(std::uint8_t targets, const hal::PublicKey& key) {
    b.push_signed(command::SignedCommand{.command = command::Command::kClearFaults,
                                         .targets = targets,
                                         .session = proto::kHostNode},
                  key);
  }

  static constexpr int kStrut = 1;
  static constexpr int kFace = 4;
  const FakeVerifier verifier;
  const hal::PublicKey kRobotKey = fake_key(3);
  StrutBench b{kStrut};
};

// One strut silent, every other strut in turn (some hold a node of the face, some do not): the
// known bits still name the face, so the board keeps rolling and reports the stale bit.
TEST(StrutNode, OneStaleStrutIsReportedAndRollingContinues) {
  constexpr int kStrut = 1;
  constexpr int kFace = 4;
  for (int silent = 0; silent < topo::kRods; ++silent) {
    if (silent == kStrut) continue;
    SCOPED_TRACE(testing::Message() << "silent strut " << silent);
    StrutBench b(kStrut);
    ASSERT_TRUE(b.node.init());
    b.set_contacts(topo::face_node_mask(kFace));
    b.set_goal(edge_goal(kFace, 0));
    b.cycle(10);
    ASSERT_EQ(b.node.telemetry().fault_word, 0);
    b.silence(silent);
    b.cycle(5);  // 50 ms: still fresh
    EXPECT_EQ(b.node.telemetry().fault_word, 0);
    b.cycle();
    EXPECT_EQ(b.node.telemetry().fault_word, kFaultStaleContacts) << "reported, not inhibiting";
    EXPECT_EQ(b.node.telemetry().unknown_struts, 1u << silent);
    EXPECT_EQ(last_status(b).fault_word, kFaultStaleContacts);
    const StrutTargets target = strut_targets_m(b.node.active_pool(), b.node.telemetry().flop_state,
                                                kStrut, RestLengthLimits{});
    b.cycle(kSettleCycles);
    const StrutTelemetry& t = b.node.telemetry();
    EXPECT_EQ(t.face, (FaceEstimate{kFace, FaceStatus::kOnFace})) << "named from the known bits";
    EXPECT_EQ(t.flop_state, pool::flop_state_index(kFace, 0));
    EXPECT_EQ(t.fault_word, kFaultStaleContacts);
    expect_commands_near(b.commanded(), target);
    EXPECT_TRUE(t.fault_history & kFaultStaleContacts);
    b.silence(silent, false);
    b.cycle();
    EXPECT_EQ(b.node.telemetry().fault_word, 0);
  }
}

// Two struts silent: a flop could hide in the unknown bits, so the board claims no state and holds.
TEST_F(RollingNode, TwoStaleStrutsHoldThenRollingResumes) {
  b.silence(5);
  b.silence(0);
  b.cycle(6);
  EXPECT_EQ(b.node.telemetry().unknown_struts, (1u << 5) | (1u << 0));
  EXPECT_EQ(b.node.telemetry().face.face, kNoFace);
  expect_held(30, kFaultStaleContacts | kFaultUnknownState);
  EXPECT_EQ(last_status(b).face, proto::kUnknown8);
  b.silence(0, false);
  b.silence(5, false);
  b.cycle(3);  // debounced again
  EXPECT_EQ(b.node.telemetry().fault_word, 0);
  EXPECT_EQ(b.node.telemetry().face.face, kFace);
  expect_moving();
}

// One strut silent while the known bits name no face (pivoting on an edge whose two apexes are
// known and up): the face is held for face_hold_timeout_us, as when airborne, then unknown, and
// the board holds its muscles until the data names a face again.
TEST_F(RollingNode, StaleContactsThatNameNoFaceHoldTheFaceThenTheMuscles) {
  const topo::Edge e = topo::kFaceList[kFace].edge(0);
  unsigned apexes = topo::face_node_mask(kFace);
  for (int f = 0; f < topo::kFaces; ++f) {
    if (topo::kFaceList[f].has(e.a) && topo::kFaceList[f].has(e.b)) {
      apexes |= topo::face_node_mask(f);
    }
  }
  int silent = -1;
  for (int r = 0; r < topo::kRods && silent < 0; ++r) {
    if (r != kStrut && (apexes & strut_node_mask(r)) == 0) silent = r;
  }
  ASSERT_GE(silent, 0);
  // The fake robot never flops: with every board's drives standing, a stalled-flop recovery
  // would start before the end of this test, which is about holding.
  b.peers_settled = false;
  b.silence(silent);
  b.set_contacts((1u << e.a) | (1u << e.b));
  b.cycle(6);
  EXPECT_EQ(b.node.telemetry().face, (FaceEstimate{kFace, FaceStatus::kHolding}));
  EXPECT_EQ(b.node.telemetry().fault_word, kFaultStaleContacts);
  expect_moving();  // the held face still rolls, as when airborne
  const int hold_cycles = static_cast<int>(FirmwareConfig{}.face_hold_timeout_us / 10'000);
  b.cycle(hold_cycles);
  EXPECT_EQ(b.node.telemetry().face.face, kNoFace);
  expect_held(20, kFaultStaleContacts | kFaultUnknownState);
  b.set_contacts(topo::face_node_mask(kFace));
  b.cycle(3);
  EXPECT_EQ(b.node.telemetry().face, (FaceEstimate{kFace, FaceStatus::kOnFace}));
  EXPECT_EQ(b.node.telemetry().fault_word, kFaultStaleContacts);
  b.cycle(kSettleCycles);
  expect_commands_near(b.commanded(), moved_to_target());
}

TEST_F(RollingNode, EstopHoldsLatchedUntilASignedClear) {
  b.push_msg(proto::EstopMsg{.stop = true, .sequence = 1, .source_node = proto::kHostNode});
  expect_held(1, kFaultEstop);
  b.push_msg(proto::EstopMsg{.stop = false});
  expect_held(20, kFaultEstop);
  EXPECT_TRUE(b.node.telemetry().estop_latched);
  push_clear(0x3F, fake_key(9));
  expect_held(2, kFaultEstop);  // another key
  EXPECT_EQ(b.node.commands().stats().last_result, command::Result::kBadSignature);
  push_clear(1u << 0, kRobotKey);
  expect_held(2, kFaultEstop);  // another board
  EXPECT_TRUE(b.node.telemetry().fault_history & kFaultEstop);
  // The source sent one frame 250 ms ago: it still asserts (kEstopAssertTimeout_us) up to 300 ms.
  push_clear(0x3F, kRobotKey);
  expect_held(2, kFaultEstop);
  EXPECT_EQ(b.node.commands().stats().last_result, command::Result::kEstopAsserted);
  EXPECT_EQ(b.node.commands().stats().clears_refused_estop, 1u);
  b.cycle(static_cast<int>(kEstopAssertTimeout_us / 10'000) - 26);  // the clear at 310 ms
  push_clear(0x3F, kRobotKey);
  b.cycle(2);  // taken at the end of the cycle that completes it
  EXPECT_FALSE(b.node.telemetry().estop_latched);
  EXPECT_EQ(b.node.telemetry().fault_word, 0);
  EXPECT_EQ(b.node.telemetry().fault_history, 0) << "the clear also clears the history";
  EXPECT_EQ(b.node.commands().stats().last_result, command::Result::kDone);
  expect_moving();
}

TEST_F(RollingNode, MissingOrStoppedGoalHolds) {
  b.set_goal(edge_goal(kFace, 0), false);
  expect_held(5, kFaultNoGoal);
  b.set_goal(edge_goal(kFace, 0));
  b.cycle();
  expect_moving();
  // The navigator repeats the goal a goal period after it sent it: 11th cycle since set_goal.
  b.cycle(StrutBench::kGoalEveryCycles - 4);
  b.cycle();
  b.stop_goal();
  b.cycle(50);  // 500 ms: the last goal is still fresh
  EXPECT_EQ(b.node.telemetry().fault_word & kFaultNoGoal, 0);
  expect_held(5, kFaultNoGoal);
}

TEST_F(RollingNode, UnknownStateHolds) {
  // Lands on a single endcap that is not on the face, e.g. after being kicked over.
  unsigned far = 0;
  for (int n = 0; n < topo::kNodes; ++n) {
    if (!topo::kFaceList[kFace].has(n)) far = 1u << n;
  }
  b.set_contacts(far);
  b.cycle(3);
  EXPECT_EQ(b.node.telemetry().face.face, kNoFace);
  expect_held(10, kFaultUnknownState);
}

TEST_F(RollingNode, MissingDriveFeedbackHolds) {
  b.drives[2].online = false;
  expect_held(5, kFaultDriveFeedback);
  b.drives[2].online = true;
  b.cycle();
  expect_moving();
}

TEST_F(RollingNode, BusErrorsAreReportedButDoNotStopRolling) {
  b.can.fail_sends = true;
  b.cycle(2);
  EXPECT_GE(b.node.telemetry().tx_failures, 2u);
  EXPECT_TRUE(b.node.telemetry().fault_word & kFaultBusError);
  b.can.fail_sends = false;
  expect_moving();
  EXPECT_TRUE(last_status(b).fault_word & kFaultBusError) << "latched until cleared";
  push_clear(1u << kStrut, kRobotKey);
  b.cycle();
  b.can.counters.error_frames = 3;
  b.cycle();
  EXPECT_TRUE(b.node.telemetry().fault_word & kFaultBusError) << "new error frames this cycle";
  push_clear(1u << kStrut, kRobotKey);
  b.cycle(2);
  EXPECT_EQ(b.node.telemetry().fault_word, 0);
}

TEST(StrutNode, FlopKeepsThePolicyUntilTheNewFaceLands) {
  StrutBench b(0);
  ASSERT_TRUE(b.node.init());
  const int from = 0;
  b.set_contacts(topo::face_node_mask(from));
  b.set_goal(edge_goal(from, 0));
  b.cycle(5);
  const int state = b.node.telemetry().flop_state;
  ASSERT_EQ(state, pool::flop_state_index(from, 0));
  const topo::Edge e = topo::kFaceList[from].edge(0);
  b.set_contacts((1u << e.a) | (1u << e.b));
  b.cycle(40);
  EXPECT_EQ(b.node.telemetry().flop_state, state);
  EXPECT_EQ(b.node.telemetry().fault_word, 0) << "pivoting on the edge is rolling, not a fault";
  int to = kNoFace;
  for (int f = 0; f < topo::kFaces; ++f) {
    if (f != from && topo::kFaceList[f].has(e.a) && topo::kFaceList[f].has(e.b)) to = f;
  }
  b.set_contacts(topo::face_node_mask(to));
  b.cycle(3);
  EXPECT_EQ(b.node.telemetry().face.face, to);
}

TEST(StrutNode, FallsBackToTheBuiltInPoolOnACorruptStore) {
  const Pool stored = make_pool(8, ramp_targets(1.05f, -0.009f));
  const FakeVerifier verifier;
  const hal::PublicKey key = fake_key(1);
  auto record = fake_signed_record(stored, key);
  {
    StrutBench b(2);
    b.node.set_pool_trust(&verifier, key);
    b.store.write(1, record);
    b.store.activate(1);
    b.node.init();
    EXPECT_EQ(b.node.telemetry().pool_source, PoolSource::kStore);
    EXPECT_EQ(b.node.telemetry().pool_error, PoolError::kOk);
    EXPECT_EQ(b.node.active_pool().version, 8u);
    b.set_contacts(topo::face_node_mask(9));
    b.set_goal(edge_goal(9, 1));
    b.cycle(kSettleCycles);
    EXPECT_EQ(b.node.telemetry().fault_word, 0);
    expect_commands_near(b.commanded(),
                         strut_targets_m(stored, b.node.telemetry().flop_state, 2, {}));
    EXPECT_EQ(last_status(b).pool_version, 8);
  }
  {
    StrutBench b(2);
    record[40] ^= 0x01;
    b.store.write(1, record);
    b.store.activate(1);
    b.node.init();
    EXPECT_EQ(b.node.telemetry().pool_source, PoolSource::kBuiltIn);
    EXPECT_EQ(b.node.telemetry().pool_error, PoolError::kBadCrc);
    EXPECT_EQ(b.node.active_pool().version, 7u);
    b.set_contacts(topo::face_node_mask(9));
    b.set_goal(edge_goal(9, 1));
    b.cycle(kSettleCycles);
    const std::uint8_t faults = b.node.telemetry().fault_word;
    EXPECT_EQ(faults, kFaultPoolInvalid) << "reported, and the board rolls on the built-in pool";
    expect_commands_near(
        b.commanded(), strut_targets_m(b.node.active_pool(), b.node.telemetry().flop_state, 2, {}));
    EXPECT_EQ(last_status(b).pool_version, 7);
    EXPECT_TRUE(last_status(b).fault_word & kFaultPoolInvalid);
  }
  {
    StrutBench b(2);  // a fresh board: no active slot is normal, not a fault
    b.node.init();
    EXPECT_EQ(b.node.telemetry().pool_error, PoolError::kNoActiveSlot);
    b.cycle();
    EXPECT_EQ(b.node.telemetry().fault_word & kFaultPoolInvalid, 0);
  }
  {
    StrutBench b(2);
    b.store.activate(0);  // active but empty
    b.node.init();
    EXPECT_EQ(b.node.telemetry().pool_error, PoolError::kEmpty);
    b.cycle();
    EXPECT_TRUE(b.node.telemetry().fault_word & kFaultPoolInvalid);
  }
}

TEST(StrutNode, FiltersAdmitExactlyTheFramesItNeeds) {
  const int strut = 4;
  StrutBench b(strut);
  ASSERT_TRUE(b.node.init());
  std::set<std::uint16_t> want;
  for (const proto::MessageDesc& m : proto::kMessages) {
    for (int k = 0; k < m.node_count; ++k) {
      const bool needed =
          m.key == proto::MsgId::kEstop || m.key == proto::MsgId::kStrutStatus ||
          m.key == proto::MsgId::kGoal || m.msg_class == proto::MsgClass::kUploadRequest ||
          (m.msg_class == proto::MsgClass::kSignedCommand && m.sender == proto::Sender::kHost) ||
          ((m.key == proto::MsgId::kMuscleRestLength || m.key == proto::MsgId::kMuscleTension) &&
           k == strut);
      if (needed) want.insert(m.can_id(k));
    }
  }
  for (std::uint16_t id = 0; id <= hal::kMaxStandardId; ++id) {
    if (proto::find_message(id) == nullptr) continue;  // unused ids may pass a class filter
    EXPECT_EQ(b.can.accepts(id), want.count(id) == 1) << "id " << id;
  }
}

TEST(StrutNode, ForwardsOnlyItsOwnDriveFeedbackToTheSink) {
  struct Sink : FrameSink {
    void on_frame(const hal::CanFrame& f) override { ids.insert(f.id); }
    std::set<std::uint16_t> ids;
  } sink;
  StrutBench b(1);
  b.node.set_frame_sink(&sink);
  b.node.init();
  for (int r = 0; r < topo::kRods; ++r) {
    b.push_msg(proto::MuscleRestLengthMsg{.strut = r});
    b.push_msg(proto::MuscleTensionMsg{.strut = r});
  }
  b.cycle();
  EXPECT_EQ(sink.ids,
            (std::set<std::uint16_t>{proto::message(proto::MsgId::kMuscleRestLength).can_id(1),
                                     proto::message(proto::MsgId::kMuscleTension).can_id(1)}));
}

TEST(StrutNode, DrainsABoundedNumberOfFramesPerCycle) {
  FirmwareConfig cfg;
  cfg.max_rx_frames_per_cycle = 8;
  StrutBench b(0, make_pool(1, ramp_targets(0.7f, 0.001f)), cfg);
  b.node.init();
  for (int i = 0; i < 20; ++i) b.push_msg(proto::StrutStatusMsg{.strut = 1});
  b.node.step();
  EXPECT_EQ(b.node.telemetry().rx_frames, 8u);
  EXPECT_EQ(b.can.rx.size(), 12u);
}

TEST(StrutNode, DoesNothingBeforeInit) {
  StrutBench b(0);
  b.cycle(3);
  EXPECT_EQ(b.can.sent_total, 0u);
  EXPECT_EQ(b.drives[0].commands, 0);
}

// The firmware version on the bus: a board given one sends a heartbeat with it once a second,
// from 1 s after init, with its uptime and state; a board without one (the simulation) sends none.
TEST(StrutNode, HeartbeatCarriesTheFirmwareVersionOncePerSecond) {
  const std::uint16_t hb_id = proto::message(proto::MsgId::kHeartbeat).can_id(4);
  const auto heartbeats = [&](StrutBench& b, int cycles) {
    std::vector<proto::HeartbeatMsg> seen;
    for (int c = 0; c < cycles; ++c) {
      const std::size_t before = b.can.sent_total;
      b.cycle();
      for (std::size_t i = b.can.sent.size() - (b.can.sent_total - before); i < b.can.sent.size();
           ++i) {
        proto::HeartbeatMsg m;
        if (b.can.sent[i].id == hb_id && proto::decode(b.can.sent[i], m)) seen.push_back(m);
      }
    }
    return seen;
  };
  StrutBench silent(4);
  ASSERT_TRUE(silent.node.init());
  EXPECT_TRUE(heartbeats(silent, 350).empty());

  StrutBench b(4);
  b.node.set_firmware_version(0xBEEF);
  ASSERT_TRUE(b.node.init());
  const std::vector<proto::HeartbeatMsg> seen = heartbeats(b, 350);
  ASSERT_EQ(seen.size(), 3u) << "at 1, 2 and 3 s";
  for (std::size_t k = 0; k < seen.size(); ++k) {
    EXPECT_EQ(seen[k].node, 4);
    EXPECT_EQ(seen[k].firmware_version, 0xBEEF);
    EXPECT_EQ(seen[k].sequence, k);
    EXPECT_EQ(seen[k].uptime_s, k + 1);
    EXPECT_EQ(seen[k].state, proto::NodeState::kHolding) << "no contacts, no goal: holding";
  }
}

}  // namespace
}  // namespace sb::fw::test
