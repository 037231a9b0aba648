// Proves that nothing on a board counts microseconds in 32 bits: a StrutNode, the CAN drive bank,
// the CAN endcap pair and strut-fw's cycle pacer behave exactly the same when their clock passes
// 2^32 us (71.6 minutes of uptime) as they do an hour earlier. On armhf (32-bit long, size_t and
// time_t) a truncated time stamp would show here as a timeout firing early or never.
#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <vector>

#include "firmware/app/cycle_pacer.hpp"
#include "firmware/drives/can_endcap_sensor_pair.hpp"
#include "firmware/drives/can_muscle_drive_bank.hpp"
#include "firmware/protocol/messages.hpp"
#include "firmware/topology/faces.hpp"
#include "tests/unit/strut_bench.hpp"

namespace sb::fw::test {
namespace {

constexpr std::uint64_t kWrap_us = std::uint64_t{1} << 32;

// What a board shows of one cycle: its decisions and every frame it sent.
struct CycleRecord {
  int face = 0;
  int flop_state = 0;
  std::uint8_t fault_word = 0;
  RecoveryKind recovery = RecoveryKind::kNone;
  bool recovery_gave_up = false;
  std::array<float, topo::kMusclesPerStrut> commanded{};
  std::vector<hal::CanFrame> sent;

  bool operator==(const CycleRecord&) const = default;
};

// One scripted run that starts every timer the node has: status freshness (a silent strut), the
// goal timeout, the face hold and landing windows (airborne), the unknown-state recovery, flops.
std::vector<CycleRecord> scripted_run(std::uint64_t start_us) {
  constexpr int kStrut = 2;
  StrutBench b(kStrut);
  b.clock.now_ = start_us;
  EXPECT_TRUE(b.node.init());
  const int face_a = 0;
  const int face_b = 9;
  const Vec3f goal = to_vec3f(topo::kFaceList[face_a].edge_outward_x6(0));
  std::vector<CycleRecord> run;
  for (int c = 0; c < 900; ++c) {
    if (c == 0) {
      b.set_contacts(topo::face_node_mask(face_a));
      b.set_goal(goal);
    }
    if (c == 200) b.silence(4);
    if (c == 212) b.silence(4, false);
    if (c == 220) b.set_contacts(topo::face_node_mask(face_b));
    if (c == 300) b.stop_goal();
    if (c == 370) b.set_goal(goal);
    if (c == 380) b.set_contacts(0);  // airborne: hold, then unknown, then a recovery
    if (c == 700) b.set_contacts(topo::face_node_mask(face_a));
    const std::size_t sent_before = b.can.sent_total;
    b.cycle();
    const StrutTelemetry& t = b.node.telemetry();
    CycleRecord r{.face = t.face.face,
                  .flop_state = t.flop_state,
                  .fault_word = t.fault_word,
                  .recovery = t.recovery,
                  .recovery_gave_up = t.recovery_gave_up,
                  .commanded = b.commanded(),
                  .sent = {}};
    const std::size_t n = b.can.sent_total - sent_before;
    for (std::size_t i = b.can.sent.size() - n; i < b.can.sent.size(); ++i) {
      r.sent.push_back(b.can.sent[i]);
    }
    run.push_back(r);
  }
  return run;
}

TEST(TimeWrap, StrutNodeRunsTheSameAcrossTwoToThe32Microseconds) {
  const std::vector<CycleRecord> early = scripted_run(1'000'000);
  // The clock passes 2^32 us at cycle 300, in the middle of the goal timeout; a second run passes
  // it during the airborne hold.
  for (const std::uint64_t start : {kWrap_us - 3'000'000, kWrap_us - 5'000'000}) {
    const std::vector<CycleRecord> wrapped = scripted_run(start);
    ASSERT_EQ(wrapped.size(), early.size());
    for (std::size_t c = 0; c < early.size(); ++c) {
      ASSERT_EQ(wrapped[c], early[c]) << "cycle " << c << ", started at " << start << " us";
    }
  }
  // The script really exercised the timers it is meant to.
  bool saw_fault = false, saw_recovery = false, saw_rolling = false;
  for (const CycleRecord& r : early) {
    saw_fault |= r.fault_word != 0;
    saw_recovery |= r.recovery != RecoveryKind::kNone;
    saw_rolling |= r.flop_state != kNoFlopState && r.fault_word == 0;
  }
  EXPECT_TRUE(saw_fault);
  EXPECT_TRUE(saw_recovery);
  EXPECT_TRUE(saw_rolling);
}

// Validity of drive feedback and endcap readings, sampled every 10 ms after one frame each.
std::vector<int> feedback_validity(std::uint64_t start_us) {
  FakeClock clock;
  clock.now_ = start_us;
  CanMuscleDriveBank bank(1, clock);
  CanEndcapSensorPair endcaps(1, clock);
  hal::CanFrame f;
  EXPECT_TRUE(proto::encode(
      proto::MuscleRestLengthMsg{.strut = 1, .rest_length_m = {0.8f, 0.8f, 0.8f, 0.8f}}, f));
  f.timestamp_us = clock.now_us();
  bank.on_frame(f);
  EXPECT_TRUE(proto::encode(proto::EndcapContactsMsg{.strut = 1,
                                                     .contact_lo = true,
                                                     .contact_hi = false,
                                                     .valid_lo = true,
                                                     .valid_hi = true,
                                                     .sequence = 0},
                            f));
  f.timestamp_us = clock.now_us();
  endcaps.on_frame(f);
  std::vector<int> seen;
  for (int i = 0; i < 15; ++i) {
    const bool drive_ok = bank.drive(0).feedback().valid;
    const bool endcap_ok = endcaps.sensor(0).read().valid;
    seen.push_back((drive_ok ? 1 : 0) | (endcap_ok ? 2 : 0));
    clock.advance_us(10'000);
  }
  return seen;
}

TEST(TimeWrap, CanFeedbackTurnsStaleOnTimeAcrossTheWrap) {
  const std::vector<int> early = feedback_validity(1'000'000);
  EXPECT_EQ(early.front(), 3);
  EXPECT_EQ(early.back(), 0) << "both stale after 140 ms";
  EXPECT_EQ(feedback_validity(kWrap_us - 25'000), early);
  EXPECT_EQ(feedback_validity(kWrap_us - 75'000), early);
}

TEST(TimeWrap, CyclePacerKeepsItsGridAcrossTheWrap) {
  for (const std::uint64_t start : {std::uint64_t{1'000'000}, kWrap_us - 25'000}) {
    app::CyclePacer pacer(10'000, start);
    std::uint64_t now = start;
    for (int i = 0; i < 6; ++i) {
      now = pacer.next_deadline_us();
      EXPECT_TRUE(pacer.on_cycle_start(now + 100)) << "start " << start << ", cycle " << i;
    }
    EXPECT_EQ(pacer.next_deadline_us(), start + std::uint64_t{7} * 10'000);
    // A 35 ms stall past the wrap: one missed deadline, three cycles skipped, grid kept.
    EXPECT_FALSE(pacer.on_cycle_start(pacer.next_deadline_us() + 35'000));
    EXPECT_EQ(pacer.missed_deadlines(), 1u);
    EXPECT_EQ(pacer.skipped_cycles(), 3u);
    EXPECT_EQ((pacer.next_deadline_us() - start) % 10'000, 0u);
  }
}

}  // namespace
}  // namespace sb::fw::test
