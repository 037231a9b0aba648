// Proves the CAN-backed drive bank and endcap sensor pair on an in-memory port: one setpoint frame
// per cycle with the four targets, feedback decoded into each drive with stamps, staleness, and
// garbage ignored; then a StrutNode wired to them over the same fake bus.
#include <gtest/gtest.h>

#include "firmware/drives/can_endcap_sensor_pair.hpp"
#include "firmware/drives/can_muscle_drive_bank.hpp"
#include "firmware/drives/frame_fanout.hpp"
#include "firmware/protocol/messages.hpp"
#include "firmware/protocol/signal_codec.hpp"
#include "firmware/strut_node.hpp"
#include "tests/unit/firmware_fakes.hpp"

namespace sb::fw::test {
namespace {

using proto::message;
using proto::MsgId;

Pool mid_range_pool() {
  PoolTargets t{};
  for (auto& kind : t) kind.fill(0.85f);
  return make_pool(3, t);
}

// A frame as a port hands it over: stamped with its receive time.
hal::CanFrame received(const hal::Clock& clock, hal::CanFrame f) {
  f.timestamp_us = clock.now_us();
  return f;
}

hal::CanFrame rest_lengths(int strut, std::array<float, 4> m) {
  hal::CanFrame f;
  EXPECT_TRUE(proto::encode(proto::MuscleRestLengthMsg{.strut = strut, .rest_length_m = m}, f));
  return f;
}

hal::CanFrame tensions(int strut, std::array<float, 4> n) {
  hal::CanFrame f;
  EXPECT_TRUE(proto::encode(proto::MuscleTensionMsg{.strut = strut, .tension_N = n}, f));
  return f;
}

hal::CanFrame contacts(int strut, bool lo, bool hi, bool valid_lo = true, bool valid_hi = true,
                       std::uint8_t seq = 0) {
  hal::CanFrame f;
  EXPECT_TRUE(proto::encode(proto::EndcapContactsMsg{.strut = strut,
                                                     .contact_lo = lo,
                                                     .contact_hi = hi,
                                                     .valid_lo = valid_lo,
                                                     .valid_hi = valid_hi,
                                                     .sequence = seq},
                            f));
  return f;
}

TEST(CanMuscleDriveBank, SendsOneSetpointFrameWithTheFourTargets) {
  FakeClock clock;
  FakeCanPort port;
  CanMuscleDriveBank bank(3, clock);
  const std::array<float, 4> targets{0.61f, 0.75f, 0.9f, 1.09f};
  for (int k = 0; k < 4; ++k) bank.drive(k).command_rest_length(targets[k]);
  EXPECT_EQ(port.sent_total, 0u) << "commanding only stores the target";
  ASSERT_EQ(bank.flush(port), FlushResult::kSent);
  ASSERT_EQ(port.sent.size(), 1u);
  const hal::CanFrame& f = port.sent[0];
  EXPECT_EQ(f.id, message(MsgId::kMuscleSetpoint).can_id(3));
  EXPECT_EQ(f.dlc, message(MsgId::kMuscleSetpoint).dlc);
  proto::MuscleSetpointMsg got;
  ASSERT_TRUE(proto::decode(f, got));
  EXPECT_EQ(got.strut, 3);
  for (int k = 0; k < 4; ++k) EXPECT_NEAR(got.rest_length_m[k], targets[k], 0.5e-4) << k;
  // The raw bytes: muscle k is the little-endian u16 at byte 2k, in 0.1 mm.
  for (int k = 0; k < 4; ++k) {
    const auto byte = static_cast<std::size_t>(k) * 2;
    const int raw = f.data[byte] | (f.data[byte + 1] << 8);
    EXPECT_EQ(raw, static_cast<int>(std::lround(targets[k] / proto::kRestLengthScale_m))) << k;
  }
  // The latest target wins; every flush is one frame.
  bank.drive(2).command_rest_length(0.8f);
  bank.drive(2).command_rest_length(0.7f);
  ASSERT_EQ(bank.flush(port), FlushResult::kSent);
  ASSERT_EQ(bank.flush(port), FlushResult::kSent);
  EXPECT_EQ(port.sent_total, 3u);
  ASSERT_TRUE(proto::decode(port.sent[2], got));
  EXPECT_NEAR(got.rest_length_m[2], 0.7f, 0.5e-4);
  EXPECT_EQ(bank.stats().setpoints_sent, 3u);
}

TEST(CanMuscleDriveBank, SendsNothingUntilEveryMuscleHasATargetOrAPosition) {
  FakeClock clock;
  FakeCanPort port;
  CanMuscleDriveBank bank(1, clock);
  EXPECT_EQ(bank.flush(port), FlushResult::kNotReady);
  bank.drive(0).command_rest_length(0.8f);
  EXPECT_EQ(bank.flush(port), FlushResult::kNotReady);
  EXPECT_EQ(port.sent_total, 0u);
  // Feedback gives the uncommanded muscles a place to stay.
  bank.on_frame(received(clock, rest_lengths(1, {0.7f, 0.71f, 0.72f, 0.73f})));
  ASSERT_EQ(bank.flush(port), FlushResult::kSent);
  proto::MuscleSetpointMsg got;
  ASSERT_TRUE(proto::decode(port.sent[0], got));
  EXPECT_NEAR(got.rest_length_m[0], 0.8f, 0.5e-4) << "commanded: its target";
  EXPECT_NEAR(got.rest_length_m[1], 0.71f, 0.5e-4) << "not commanded: where it is";
  EXPECT_NEAR(got.rest_length_m[3], 0.73f, 0.5e-4);
  EXPECT_EQ(bank.stats().not_ready, 2u);
}

// Found by fuzz_strut_node (tests/fuzz/corpus/fuzz_strut_node/regression-bank-echo-outside-travel):
// a drive booting at 0.549 m had that length sent back to it as its setpoint.
TEST(CanMuscleDriveBank, NeverSendsAnUncommandedMuscleALengthOutsideItsTravel) {
  FakeClock clock;
  FakeCanPort port;
  CanMuscleDriveBank bank(1, clock);
  const auto report = [&](std::array<float, 4> m) {
    hal::CanFrame f = rest_lengths(1, m);
    f.timestamp_us = clock.now_us();
    bank.on_frame(f);
  };
  // One unit of the frame's 0.1 mm beyond each end.
  const auto unit = static_cast<float>(proto::kRestLengthScale_m);
  const float below = static_cast<float>(hal::kMinRestLength_m) - unit;
  const float above = static_cast<float>(hal::kMaxRestLength_m) + unit;
  for (const std::array<float, 4>& m : {std::array<float, 4>{0.8f, below, 0.8f, 0.8f},
                                        std::array<float, 4>{0.8f, 0.8f, 0.8f, above}}) {
    report(m);
    EXPECT_EQ(bank.flush(port), FlushResult::kNotReady);
  }
  EXPECT_EQ(port.sent_total, 0u);
  report({0.8f, static_cast<float>(hal::kMinRestLength_m), 0.8f,
          static_cast<float>(hal::kMaxRestLength_m)});
  ASSERT_EQ(bank.flush(port), FlushResult::kSent) << "at the ends of the travel: sent";
  proto::MuscleSetpointMsg got;
  ASSERT_TRUE(proto::decode(port.sent[0], got));
  EXPECT_NEAR(got.rest_length_m[1], hal::kMinRestLength_m, 0.5e-4);
  EXPECT_NEAR(got.rest_length_m[3], hal::kMaxRestLength_m, 0.5e-4);
}

TEST(CanMuscleDriveBank, ReportsAFailedSendWithoutWaiting) {
  FakeClock clock;
  FakeCanPort port;
  port.fail_sends = true;
  CanMuscleDriveBank bank(0, clock);
  for (int k = 0; k < 4; ++k) bank.drive(k).command_rest_length(0.8f);
  EXPECT_EQ(bank.flush(port), FlushResult::kSendFailed);
  EXPECT_EQ(bank.stats().send_failures, 1u);
}

TEST(CanMuscleDriveBank, DecodesFeedbackIntoEachDriveWithStamps) {
  FakeClock clock;
  CanMuscleDriveBank bank(4, clock);
  for (int k = 0; k < 4; ++k) EXPECT_FALSE(bank.drive(k).feedback().valid) << "never heard";
  bank.on_frame(received(clock, rest_lengths(4, {0.6f, 0.8f, 1.0f, 1.1f})));
  const std::uint64_t t_rest = clock.now_us();
  clock.advance_us(3'000);
  bank.on_frame(received(clock, tensions(4, {12.5f, 50.0f, 180.3f, 0.0f})));
  const std::array<float, 4> want_len{0.6f, 0.8f, 1.0f, 1.1f};
  const std::array<float, 4> want_t{12.5f, 50.0f, 180.3f, 0.0f};
  for (int k = 0; k < 4; ++k) {
    const hal::MuscleFeedback fb = bank.drive(k).feedback();
    EXPECT_TRUE(fb.valid) << k;
    EXPECT_NEAR(fb.rest_length_m, want_len[k], 0.5e-4) << k;
    EXPECT_NEAR(fb.tension_N, want_t[k], 0.05f) << k;
    EXPECT_EQ(fb.stamp_us, t_rest) << "stamped by the rest-length frame, not the tension frame";
    EXPECT_FALSE(fb.stalled);
  }
  EXPECT_EQ(bank.stats().rest_length_frames, 1u);
  EXPECT_EQ(bank.stats().tension_frames, 1u);
}

TEST(CanMuscleDriveBank, ADriveNotHeardFromTurnsInvalid) {
  FakeClock clock;
  CanMuscleDriveBank bank(2, clock, 100'000);
  bank.on_frame(received(clock, tensions(2, {1, 2, 3, 4})));
  EXPECT_FALSE(bank.drive(0).feedback().valid) << "tension alone says nothing about position";
  bank.on_frame(received(clock, rest_lengths(2, {0.8f, 0.8f, 0.8f, 0.8f})));
  clock.advance_us(100'000);
  EXPECT_TRUE(bank.drive(0).feedback().valid) << "exactly at the limit is still fresh";
  clock.advance_us(1);
  EXPECT_FALSE(bank.drive(0).feedback().valid);
  EXPECT_NEAR(bank.drive(0).feedback().rest_length_m, 0.8f, 1e-4) << "last value kept";
  bank.on_frame(received(clock, rest_lengths(2, {0.9f, 0.8f, 0.8f, 0.8f})));
  EXPECT_TRUE(bank.drive(0).feedback().valid) << "heard again";
}

TEST(CanMuscleDriveBank, IgnoresGarbageAndOtherStrutsFrames) {
  FakeClock clock;
  CanMuscleDriveBank bank(1, clock);
  bank.on_frame(received(clock, rest_lengths(0, {0.7f, 0.7f, 0.7f, 0.7f})));  // another strut's
  bank.on_frame(received(clock, rest_lengths(2, {0.7f, 0.7f, 0.7f, 0.7f})));
  bank.on_frame(received(clock, tensions(5, {9, 9, 9, 9})));
  bank.on_frame(received(clock, contacts(1, true, true)));  // right strut, not a drive frame
  hal::CanFrame junk;
  junk.id = 0x7FF;
  junk.dlc = 8;
  junk.data.fill(0xAB);
  bank.on_frame(received(clock, junk));
  for (int k = 0; k < 4; ++k) EXPECT_FALSE(bank.drive(k).feedback().valid);
  EXPECT_EQ(bank.stats().rejected_frames, 0u) << "foreign frames are not malformed";

  hal::CanFrame short_frame = rest_lengths(1, {0.7f, 0.7f, 0.7f, 0.7f});
  short_frame.dlc = 5;
  bank.on_frame(received(clock, short_frame));
  hal::CanFrame bad_dlc = tensions(1, {1, 1, 1, 1});
  bad_dlc.dlc = 15;
  bank.on_frame(received(clock, bad_dlc));
  EXPECT_FALSE(bank.drive(0).feedback().valid);
  EXPECT_EQ(bank.drive(0).feedback().tension_N, 0.0f);
  EXPECT_EQ(bank.stats().rejected_frames, 2u);
  EXPECT_EQ(bank.stats().rest_length_frames, 0u);
}

TEST(CanEndcapSensorPair, DecodesItsStrutsContactsAndValidity) {
  FakeClock clock;
  CanEndcapSensorPair pair(5, clock);
  EXPECT_FALSE(pair.sensor(0).read().valid) << "never heard";
  EXPECT_FALSE(pair.sensor(1).read().valid);
  pair.on_frame(received(clock, contacts(5, false, true, true, true, 42)));
  hal::ContactReading lo = pair.sensor(0).read();
  hal::ContactReading hi = pair.sensor(1).read();
  EXPECT_FALSE(lo.in_contact);
  EXPECT_TRUE(hi.in_contact);
  EXPECT_TRUE(lo.valid);
  EXPECT_TRUE(hi.valid);
  EXPECT_EQ(lo.stamp_us, clock.now_us());
  EXPECT_EQ(pair.last_sequence(), 42);
  // Each sensor's own validity bit.
  pair.on_frame(received(clock, contacts(5, true, true, true, false)));
  EXPECT_TRUE(pair.sensor(0).read().valid);
  EXPECT_TRUE(pair.sensor(0).read().in_contact);
  EXPECT_FALSE(pair.sensor(1).read().valid);
  EXPECT_EQ(pair.stats().frames, 2u);
}

TEST(CanEndcapSensorPair, GoesStaleAndIgnoresGarbage) {
  FakeClock clock;
  CanEndcapSensorPair pair(0, clock, 50'000);
  pair.on_frame(received(clock, contacts(0, true, false)));
  clock.advance_us(50'001);
  EXPECT_FALSE(pair.sensor(0).read().valid);
  EXPECT_TRUE(pair.sensor(0).read().in_contact) << "last value kept, but not trusted";
  pair.on_frame(received(clock, contacts(1, false, false)));  // another strut's
  pair.on_frame(received(clock, rest_lengths(0, {0.8f, 0.8f, 0.8f, 0.8f})));
  hal::CanFrame short_frame = contacts(0, false, false);
  short_frame.dlc = 1;
  pair.on_frame(received(clock, short_frame));
  EXPECT_FALSE(pair.sensor(0).read().valid);
  EXPECT_TRUE(pair.sensor(0).read().in_contact);
  EXPECT_EQ(pair.stats().frames, 1u);
  EXPECT_EQ(pair.stats().rejected_frames, 1u);
  pair.on_frame(received(clock, contacts(0, false, false)));
  EXPECT_TRUE(pair.sensor(0).read().valid);
  EXPECT_FALSE(pair.sensor(0).read().in_contact);
}

// A StrutNode on one fake bus, its drives and sensors the CAN-backed ones, as in strut-fw.
struct CanBoard {
  explicit CanBoard(int strut)
      : drives(strut, clock),
        endcaps(strut, clock),
        sink({&drives, &endcaps}),
        node(strut,
             StrutHardware{can, clock, drives.drive_pointers(), endcaps.sensor_pointers(), store},
             mid_range_pool()) {
    node.set_frame_sink(&sink);
    can.clock = &clock;
  }
  void cycle() {
    clock.advance_us(10'000);
    node.step();
    drives.flush(can);
  }
  FakeClock clock;
  FakeCanPort can;
  FakeStore store;
  CanMuscleDriveBank drives;
  CanEndcapSensorPair endcaps;
  FrameFanout<2> sink;
  StrutNode node;
};

TEST(CanBoard, StrutNodeReadsSensorsAndFeedbackFromTheBusAndSendsOneSetpointPerCycle) {
  CanBoard b(2);
  ASSERT_TRUE(b.node.init());
  EXPECT_TRUE(b.can.accepts(message(MsgId::kEndcapContacts).can_id(2)))
      << "a board with a sink wakes for its own endcap frames";
  EXPECT_FALSE(b.can.accepts(message(MsgId::kEndcapContacts).can_id(3)));

  b.cycle();
  EXPECT_TRUE(b.node.telemetry().fault_word & kFaultSensorInvalid) << "no sensor frame yet";
  EXPECT_TRUE(b.node.telemetry().fault_word & kFaultDriveFeedback) << "no feedback yet";
  EXPECT_EQ(b.can.last_sent(message(MsgId::kMuscleSetpoint).can_id(2)), nullptr)
      << "nothing to hold to before the drives report";

  b.can.rx.push(contacts(2, true, false));
  b.can.rx.push(rest_lengths(2, {0.8f, 0.81f, 0.82f, 0.83f}));
  b.can.rx.push(tensions(2, {40, 41, 42, 43}));
  b.can.sent.clear();
  b.cycle();
  const StrutTelemetry& t = b.node.telemetry();
  EXPECT_FALSE(t.fault_word & kFaultSensorInvalid);
  EXPECT_FALSE(t.fault_word & kFaultDriveFeedback);
  EXPECT_EQ(b.endcaps.stats().frames, 1u);
  EXPECT_EQ(b.drives.stats().rest_length_frames, 1u);
  EXPECT_EQ(b.drives.stats().tension_frames, 1u);
  // Holding (no goal, stale contacts): the setpoint is where the muscles are.
  const hal::CanFrame* sp = b.can.last_sent(message(MsgId::kMuscleSetpoint).can_id(2));
  ASSERT_NE(sp, nullptr);
  proto::MuscleSetpointMsg msg;
  ASSERT_TRUE(proto::decode(*sp, msg));
  EXPECT_NEAR(msg.rest_length_m[1], 0.81f, 0.5e-4);
  EXPECT_EQ(b.can.sent.size(), 2u) << "one status and one setpoint frame per cycle";
  const hal::CanFrame* st = b.can.last_sent(message(MsgId::kStrutStatus).can_id(2));
  ASSERT_NE(st, nullptr);
  proto::StrutStatusMsg status;
  ASSERT_TRUE(proto::decode(*st, status));
  EXPECT_TRUE(status.contact_valid);
  EXPECT_TRUE(status.contact_lo);

  // The sensor board falls silent: the readings go stale and the board says so.
  b.can.rx.push(rest_lengths(2, {0.8f, 0.81f, 0.82f, 0.83f}));
  for (int i = 0; i < 6; ++i) b.cycle();
  EXPECT_TRUE(b.node.telemetry().fault_word & kFaultSensorInvalid);
}

TEST(CanBoard, WithoutASinkTheEndcapFramesAreFilteredOut) {
  FakeClock clock;
  FakeCanPort can;
  FakeStore store;
  FakeDrive d0{clock}, d1{clock}, d2{clock}, d3{clock};
  FakeEndcap e0, e1;
  StrutNode node(1, StrutHardware{can, clock, {&d0, &d1, &d2, &d3}, {&e0, &e1}, store},
                 mid_range_pool());
  ASSERT_TRUE(node.init());
  EXPECT_FALSE(can.accepts(message(MsgId::kEndcapContacts).can_id(1)));
}

}  // namespace
}  // namespace sb::fw::test
