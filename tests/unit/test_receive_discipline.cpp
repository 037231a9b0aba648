// The receive discipline (docs/ARCHITECTURE.md): ages from receive stamps, the queue drained every
// cycle, sequence and rate checks, a duplicate strut id, ranges checked where values enter. Each
// bound is tried at both sides.
#include <gtest/gtest.h>

#include <cstdio>
#include <vector>

#include "firmware/drives/can_muscle_drive_bank.hpp"
#include "firmware/safety/rx_checks.hpp"
#include "tests/unit/signed_commands.hpp"
#include "tests/unit/strut_bench.hpp"
#include "tests/unit/thread_cpu_clock.hpp"

namespace sb::fw::test {
namespace {

using ::sb::test::thread_cpu_s;

constexpr int kStrut = 1;
constexpr int kFace = 4;
constexpr std::uint64_t kCycle_us = 10'000;

Vec3f unit_goal() {
  const Vec3f g = to_vec3f(topo::kFaceList[kFace].edge_outward_x6(0));
  return (1.0f / norm(g)) * g;
}

// A board rolling on kFace with every peer and the navigator talking, strut `silent` silent.
struct Rolling {
  explicit Rolling(int silent = -1) {
    EXPECT_TRUE(b.node.init());
    if (silent >= 0) b.silence(silent);
    b.set_contacts(topo::face_node_mask(kFace));
    b.set_goal(unit_goal());
    b.cycle(10);
  }
  // The stamp of a frame received age_us before the next cycle's step.
  std::uint64_t received_before_next_step(std::uint64_t age_us) const {
    return b.clock.now_us() + kCycle_us - age_us;
  }
  template <typename Msg>
  void push_stamped(const Msg& m, std::uint64_t rx_us) {
    hal::CanFrame f;
    ASSERT_TRUE(proto::encode(m, f));
    f.timestamp_us = rx_us;
    b.push(f);
  }
  // Strut 4's two contact bits as the rolling face has them, and the opposite ones: a frame
  // carrying the opposite bits shows whether it was taken.
  static constexpr unsigned kFour = topo::face_node_mask(kFace) & strut_node_mask(4);
  static constexpr unsigned kFourFlipped = ~kFour & strut_node_mask(4);
  proto::StrutStatusMsg flipped_status_of_4() {
    return status_of(4, (kFourFlipped & (1u << 8)) != 0, (kFourFlipped & (1u << 9)) != 0);
  }
  unsigned bits_of_4() const { return t().contacts.contacts & strut_node_mask(4); }
  proto::StrutStatusMsg status_of(int strut, bool lo = false, bool hi = false) {
    proto::StrutStatusMsg s;
    s.strut = strut;
    s.contact_lo = lo;
    s.contact_hi = hi;
    s.contact_valid = true;
    s.drives_settled = true;
    s.sequence = b.peer_sequence[static_cast<std::size_t>(strut)]++;
    return s;
  }
  const StrutTelemetry& t() const { return b.node.telemetry(); }
  StrutBench b{kStrut};
};

// ---- 2. Ages from receive stamps -------------------------------------------------------------

TEST(ReceiveStamps, AStatusFrame40MsOldIsFreshAnd60MsOldIsStale) {
  for (const std::uint64_t age_us : {40'000u, 50'000u, 50'001u, 60'000u}) {
    SCOPED_TRACE(testing::Message() << "age " << age_us << " us");
    Rolling r(4);
    ASSERT_EQ(r.t().unknown_struts, 1u << 4);
    r.push_stamped(r.status_of(4), r.received_before_next_step(age_us));
    r.b.cycle();
    // Stamped at the cycle start, as before, every one of them would count as fresh.
    EXPECT_EQ(r.t().unknown_struts, age_us <= 50'000u ? 0u : 1u << 4);
  }
}

TEST(ReceiveStamps, TheGoalAndTheEstopAreAgedFromTheirStamps) {
  const std::uint64_t goal_timeout_us = FirmwareConfig{}.goal_timeout_us;
  for (const std::uint64_t age_us : {goal_timeout_us, goal_timeout_us + 1}) {
    Rolling r;
    r.b.stop_goal();
    r.push_stamped(proto::GoalMsg{.direction_body = unit_goal(), .sequence = 200, .valid = true},
                   r.received_before_next_step(age_us));
    r.b.cycle();
    EXPECT_EQ(r.t().goal_fresh, age_us <= goal_timeout_us) << age_us;
  }
  for (const std::uint64_t age_us :
       {std::uint64_t{kEstopAssertTimeout_us}, std::uint64_t{kEstopAssertTimeout_us} + 1}) {
    Rolling r;
    r.push_stamped(proto::EstopMsg{.stop = true, .sequence = 1, .source_node = 10},
                   r.received_before_next_step(age_us));
    r.b.cycle();
    EXPECT_TRUE(r.t().estop_latched) << "a stop latches whatever its age";
  }
}

TEST(ReceiveStamps, DriveFeedbackIsAgedFromTheFramesStamp) {
  FakeClock clock;
  CanMuscleDriveBank bank(2, clock, 50'000);
  for (const std::uint64_t age_us : {40'000u, 60'000u}) {
    hal::CanFrame f;
    ASSERT_TRUE(proto::encode(
        proto::MuscleRestLengthMsg{.strut = 2, .rest_length_m = {0.8f, 0.8f, 0.8f, 0.8f}}, f));
    f.timestamp_us = clock.now_us() - age_us;
    bank.on_frame(f);
    EXPECT_EQ(bank.drive(0).feedback().stamp_us, f.timestamp_us);
    EXPECT_EQ(bank.drive(0).feedback().valid, age_us == 40'000u) << age_us;
  }
}

// ---- 3. The queue drained every cycle --------------------------------------------------------

TEST(Drain, EverythingAPortQueuesIsTakenInOneCycleAndTheRestCounted) {
  ASSERT_EQ(FirmwareConfig{}.max_rx_frames_per_cycle, static_cast<int>(hal::kRxQueueFrames));
  for (const std::size_t queued : {hal::kRxQueueFrames - 1, hal::kRxQueueFrames + 1}) {
    StrutBench b(0);
    b.node.init();
    for (std::size_t i = 0; i < queued; ++i) {
      b.push_msg(proto::StrutStatusMsg{.strut = 1, .sequence = static_cast<std::uint8_t>(i)});
    }
    b.node.step();
    const bool over = queued > hal::kRxQueueFrames;
    EXPECT_EQ(b.node.telemetry().rx_frames, over ? hal::kRxQueueFrames : queued);
    EXPECT_EQ(b.can.rx.size(), over ? 1u : 0u);
    EXPECT_EQ(b.node.telemetry().rx_bound_cycles, over ? 1u : 0u);
  }
}

// The step's cost per received frame: a cycle's normal traffic (one status frame from each peer)
// against a full queue of peers' status frames, the node rolling in both. Printed for
// docs/RESULTS.md; bounded loosely so a pathological cost fails. In the thread's CPU time, so
// other processes on the machine neither inflate the figure nor fail the bound.
TEST(Drain, CostPerFrameOfAFullQueue) {
  constexpr int kCycles = 400;
  constexpr std::size_t kNormal = topo::kRods - 1;
  const auto run = [](std::size_t frames_per_cycle) {
    StrutBench b(kStrut);
    b.node.init();
    b.set_contacts(topo::face_node_mask(kFace));
    b.set_goal(unit_goal());
    b.cycle(10);
    std::array<std::uint8_t, topo::kRods> seq = b.peer_sequence;
    const std::uint16_t contacts = static_cast<std::uint16_t>(topo::face_node_mask(kFace));
    double total_s = 0.0;
    for (int c = 0; c < kCycles; ++c) {
      for (std::size_t i = 0; i < frames_per_cycle; ++i) {
        const int peer = static_cast<int>(i % kNormal) + (static_cast<int>(i % kNormal) >= kStrut);
        b.push_msg(proto::StrutStatusMsg{.strut = peer,
                                         .contact_lo = ((contacts >> (2 * peer)) & 1u) != 0,
                                         .contact_hi = ((contacts >> (2 * peer + 1)) & 1u) != 0,
                                         .contact_valid = true,
                                         .drives_settled = false,
                                         .sequence = seq[static_cast<std::size_t>(peer)]++});
      }
      if (c % StrutBench::kGoalEveryCycles == 0) {
        b.push_msg(proto::GoalMsg{
            .direction_body = unit_goal(), .sequence = b.goal_sequence++, .valid = true});
      }
      b.clock.advance_us(kCycle_us);
      const double t0 = thread_cpu_s();
      b.node.step();
      total_s += thread_cpu_s() - t0;
      EXPECT_EQ(b.can.rx.size(), 0u);
      EXPECT_EQ(b.node.telemetry().fault_word, 0);
    }
    return total_s / kCycles;
  };
  const double normal_s = run(kNormal);
  const double full_s = run(hal::kRxQueueFrames - 1);  // and the goal: a full queue
  const double extra = static_cast<double>(hal::kRxQueueFrames - 1 - kNormal);
  const double per_frame_us = (full_s - normal_s) / extra * 1e6;
  std::printf(
      "step: %.2f us with %zu status frames, %.2f us with a full queue (%zu): "
      "%.3f us per frame\n",
      normal_s * 1e6, kNormal, full_s * 1e6, hal::kRxQueueFrames, per_frame_us);
  EXPECT_LT(full_s, 0.002) << "a full queue must not take a fifth of the cycle";
}

// ---- 4. Sequence and rate --------------------------------------------------------------------

TEST(SequenceCheck, NextJumpRepeatAndBehindAtBothSidesOfTheWindow) {
  SequenceCounters c;
  SequenceCheck s;
  EXPECT_EQ(s.on(10, c), SeqVerdict::kNext);
  EXPECT_EQ(s.on(11, c), SeqVerdict::kNext);
  EXPECT_EQ(s.on(11, c), SeqVerdict::kRepeat);
  EXPECT_EQ(s.on(13, c), SeqVerdict::kJump);
  // 13 taken: 16 behind is an older frame, 17 behind a restarted sender.
  EXPECT_EQ(s.on(static_cast<std::uint8_t>(13 - kSequenceBehindWindow), c), SeqVerdict::kBehind);
  EXPECT_EQ(s.on(12, c), SeqVerdict::kBehind);
  EXPECT_EQ(s.on(static_cast<std::uint8_t>(13 - kSequenceBehindWindow - 1), c), SeqVerdict::kJump);
  EXPECT_EQ(c.repeats, 1u);
  EXPECT_EQ(c.behind, 2u);
  EXPECT_EQ(c.jumps, 2u);
  EXPECT_EQ(s.on(255, c), SeqVerdict::kJump);
  EXPECT_EQ(s.on(0, c), SeqVerdict::kNext) << "wraps";
}

TEST(RateLimit, MaxFramesPerPeriodThenANewWindow) {
  RateLimit r(100'000, 2);
  EXPECT_TRUE(r.take(1'000'000));
  EXPECT_TRUE(r.take(1'099'999));
  EXPECT_FALSE(r.take(1'099'999));
  EXPECT_TRUE(r.take(1'100'000)) << "the window ends a period after its first frame";
  EXPECT_TRUE(r.take(1'150'000));
  EXPECT_FALSE(r.take(1'199'999));
}

TEST(RxChecks, StatusFramesARepeatAndAnOlderFrameAreNotTakenAJumpIs) {
  Rolling r;
  r.b.silence(4);
  ASSERT_EQ(r.bits_of_4(), Rolling::kFour);
  // A repeat of 4's last number carrying other bits is not taken.
  proto::StrutStatusMsg s = r.flipped_status_of_4();
  s.sequence = static_cast<std::uint8_t>(s.sequence - 1);
  r.push_stamped(s, r.received_before_next_step(0));
  r.b.cycle();
  EXPECT_EQ(r.t().peer_status_sequence.repeats, 1u);
  EXPECT_EQ(r.bits_of_4(), Rolling::kFour);
  s.sequence = static_cast<std::uint8_t>(s.sequence - 2);  // behind
  r.push_stamped(s, r.received_before_next_step(0));
  r.b.cycle();
  EXPECT_EQ(r.t().peer_status_sequence.behind, 1u);
  EXPECT_EQ(r.bits_of_4(), Rolling::kFour);
  s.sequence = static_cast<std::uint8_t>(r.b.peer_sequence[4] + 3);  // three lost: a jump
  r.push_stamped(s, r.received_before_next_step(0));
  r.b.cycle();
  EXPECT_EQ(r.t().peer_status_sequence.jumps, 1u);
  EXPECT_EQ(r.bits_of_4(), Rolling::kFourFlipped) << "taken";
}

TEST(RxChecks, GoalFramesBeyondTheRateAreIgnoredAndCounted) {
  Rolling r;
  r.b.stop_goal();
  r.b.cycle(StrutBench::kGoalEveryCycles);  // a new window
  const std::uint8_t seq = r.b.goal_sequence;
  for (int i = 0; i <= kGoalFramesPerPeriod; ++i) {
    r.b.push_msg(proto::GoalMsg{.direction_body = unit_goal(),
                                .sequence = static_cast<std::uint8_t>(seq + i),
                                .valid = true});
  }
  r.b.cycle();
  EXPECT_EQ(r.t().goal_rate_refused, 1u);
  EXPECT_EQ(r.t().goal_sequence.not_taken(), 0u);
  r.b.push_msg(proto::GoalMsg{.direction_body = unit_goal(),
                              .sequence = static_cast<std::uint8_t>(seq + kGoalFramesPerPeriod),
                              .valid = true});
  r.b.cycle();
  EXPECT_EQ(r.t().goal_sequence.repeats, 0u) << "the refused frame was never taken";
}

TEST(RxChecks, EstopSequenceIsCountedAndEveryStopTaken) {
  Rolling r;
  r.b.push_msg(proto::EstopMsg{.stop = true, .sequence = 5, .source_node = 10});
  r.b.push_msg(proto::EstopMsg{.stop = true, .sequence = 5, .source_node = 10});
  r.b.push_msg(proto::EstopMsg{.stop = true, .sequence = 9, .source_node = 10});
  r.b.push_msg(proto::EstopMsg{.stop = true, .sequence = 0, .source_node = 11});  // a new source
  r.b.cycle();
  EXPECT_TRUE(r.t().estop_latched);
  EXPECT_EQ(r.t().estop_sequence.repeats, 1u);
  EXPECT_EQ(r.t().estop_sequence.jumps, 1u);
  EXPECT_EQ(r.t().estop_source, 10);
}

TEST(RxChecks, SignedCommandFramesBeyondTheRateAreIgnoredAndCounted) {
  for (const int frames : {kCommandFramesPerCycle, kCommandFramesPerCycle + 1}) {
    Rolling r;
    hal::CanFrame f;
    ASSERT_TRUE(proto::encode(proto::CommandArgsMsg{.session = proto::kHostNode}, f));
    for (int i = 0; i < frames; ++i) r.b.push(f);
    r.b.cycle();
    EXPECT_EQ(r.t().command_rate_refused, frames > kCommandFramesPerCycle ? 1u : 0u);
  }
}

// ---- 5. Duplicate strut id -------------------------------------------------------------------

TEST(DuplicateId, AStatusFrameWithTheOwnIdIsCountedAndReportedForAHeartbeatPeriod) {
  Rolling r;
  EXPECT_FALSE(r.t().duplicate_id);
  proto::StrutStatusMsg s;
  s.strut = kStrut;
  s.contact_valid = true;
  r.b.push_msg(s);
  r.b.cycle();
  EXPECT_EQ(r.t().duplicate_id_frames, 1u);
  EXPECT_TRUE(r.t().duplicate_id);
  EXPECT_EQ(r.t().fault_word, 0) << "reported, not a reason to hold";
  const int period_cycles = static_cast<int>(period_us(proto::MsgId::kHeartbeat) / kCycle_us);
  r.b.cycle(period_cycles);
  EXPECT_TRUE(r.t().duplicate_id);
  r.b.cycle();
  EXPECT_FALSE(r.t().duplicate_id);
}

// Both boards on one id say so on the bus: the heartbeat's state is "duplicate id" while one of
// the other's status frames was heard within the heartbeat period, and "running" again after.
TEST(DuplicateId, TheHeartbeatSaysDuplicateIdWhileItLasts) {
  StrutBench b(kStrut);
  b.node.set_firmware_version(0x1234);  // a board that announces itself sends heartbeats
  ASSERT_TRUE(b.node.init());
  b.set_contacts(topo::face_node_mask(kFace));
  b.set_goal(unit_goal());
  const std::uint16_t id = proto::message(proto::MsgId::kHeartbeat).can_id(kStrut);
  std::vector<proto::NodeState> states;
  const auto run = [&](int n, bool duplicate) {
    for (int i = 0; i < n; ++i) {
      if (duplicate) b.push_msg(proto::StrutStatusMsg{.strut = kStrut, .contact_valid = true});
      const std::size_t before = b.can.sent_total;
      b.cycle();
      for (std::size_t k = b.can.sent.size() - (b.can.sent_total - before); k < b.can.sent.size();
           ++k) {
        proto::HeartbeatMsg m;
        if (b.can.sent[k].id == id && proto::decode(b.can.sent[k], m)) states.push_back(m.state);
      }
    }
  };
  const int period_cycles = static_cast<int>(period_us(proto::MsgId::kHeartbeat) / kCycle_us);
  run(period_cycles + 1, false);
  ASSERT_FALSE(states.empty());
  EXPECT_EQ(states.back(), proto::NodeState::kRunning);
  run(period_cycles, true);
  EXPECT_EQ(states.back(), proto::NodeState::kDuplicateId);
  run(2 * period_cycles + 1, false);
  EXPECT_EQ(states.back(), proto::NodeState::kRunning);
}

// ---- 6. Ranges where values enter ------------------------------------------------------------

TEST(Ranges, StrutIdOutsideZeroToFiveNeverRuns) {
  for (const int id : {-1, 0, 5, 6}) {
    StrutBench b(id);
    const bool valid = id >= 0 && id < topo::kRods;
    EXPECT_EQ(b.node.valid_id(), valid) << id;
    EXPECT_EQ(b.node.init(), valid) << id;
    if (!valid) {
      b.node.step();
      EXPECT_EQ(b.can.sent_total, 0u) << id;
    }
  }
}

TEST(Ranges, APeersFaceAndFlopStateOutOfRangeAreNotTaken) {
  struct Case {
    std::uint8_t face;
    std::uint8_t flop_state;
    bool in_range;
  };
  for (const Case c : {Case{19, 47, true}, Case{proto::kUnknown8, proto::kUnknown8, true},
                       Case{20, 0, false}, Case{0, 48, false}}) {
    Rolling r;
    r.b.silence(4);
    proto::StrutStatusMsg s = r.flipped_status_of_4();
    s.face = c.face;
    s.flop_state = c.flop_state;
    r.push_stamped(s, r.received_before_next_step(0));
    r.b.cycle();
    EXPECT_EQ(r.t().rx_out_of_range, c.in_range ? 0u : 1u)
        << int{c.face} << " " << int{c.flop_state};
    EXPECT_EQ(r.bits_of_4(), c.in_range ? Rolling::kFourFlipped : Rolling::kFour);
  }
}

TEST(Ranges, AGoalToRollTowardIsAUnitVector) {
  struct Case {
    Vec3f dir;
    bool valid;
    bool in_range;
  };
  for (const Case c : {Case{{0.7074f, 0.7074f, 0.0f}, true, true},   // norm 1.0004
                       Case{{0.7090f, 0.7090f, 0.0f}, true, false},  // norm 1.0027
                       Case{{0.6f, 0.0f, 0.0f}, true, false},
                       Case{{0.0f, 0.0f, 0.0f}, false, true}}) {  // "stop": no direction
    Rolling r;
    r.b.stop_goal();
    r.b.cycle(StrutBench::kGoalEveryCycles);
    r.b.push_msg(
        proto::GoalMsg{.direction_body = c.dir, .sequence = r.b.goal_sequence, .valid = c.valid});
    r.b.cycle();
    EXPECT_EQ(r.t().rx_out_of_range, c.in_range ? 0u : 1u) << c.dir.x;
  }
}

// A source outside the node ids cannot be read, and an e-stop frame that cannot be read latches
// (fail-safe), named as unreadable and counted there, not as out of range.
TEST(Ranges, AnEstopSourceMustBeANodeNotAReportedValue) {
  for (const std::uint8_t source :
       {std::uint8_t{250}, kEstopSourceFirstReserved, kEstopSourceUnreadable, kEstopSourceBootHold,
        kEstopSourceNone}) {
    Rolling r;
    r.b.push_msg(proto::EstopMsg{.stop = true, .sequence = 0, .source_node = source});
    r.b.cycle();
    const bool node = source < kEstopSourceFirstReserved;
    EXPECT_TRUE(r.t().estop_latched) << int{source};
    EXPECT_EQ(r.t().estop_source, node ? source : kEstopSourceUnreadable) << int{source};
    EXPECT_EQ(r.t().estop_unreadable, node ? 0u : 1u) << int{source};
    EXPECT_EQ(r.t().rx_out_of_range, 0u) << int{source};
  }
}

}  // namespace
}  // namespace sb::fw::test
