// The in-process bus's two timings and its late/delay faults, seen from the ports.
#include <gtest/gtest.h>

#include "sim_hal/bus/in_process_bus.hpp"

namespace sb::sim {
namespace {

hal::CanFrame frame(std::uint16_t id) {
  hal::CanFrame f;
  f.id = id;
  f.dlc = 1;
  return f;
}

bool has_frame(InProcessPort& p) {
  hal::CanFrame f;
  return p.poll(f) == hal::CanStatus::kOk;
}

TEST(InProcessBus, NextCycleTimingDeliversAtTheNextDeliverOnly) {
  InProcessBus bus(2, 1);
  bus.deliver(0);
  ASSERT_EQ(bus.port(0).send(frame(0x80), 0), hal::CanStatus::kOk);
  EXPECT_FALSE(has_frame(bus.port(1)));
  bus.deliver(10'000);
  EXPECT_TRUE(has_frame(bus.port(1)));
  EXPECT_FALSE(has_frame(bus.port(0))) << "a sender does not hear itself";
}

TEST(InProcessBus, AtSendTimingDeliversAtOnceStampedWithTheCycle) {
  InProcessBus bus(2, 1, {}, BusTiming::kAtSend);
  bus.deliver(20'000);
  ASSERT_EQ(bus.port(0).send(frame(0x80), 0), hal::CanStatus::kOk);
  hal::CanFrame f;
  ASSERT_EQ(bus.port(1).poll(f), hal::CanStatus::kOk);
  EXPECT_EQ(f.timestamp_us, 20'000u);
  EXPECT_EQ(bus.stats().frames_delivered_at_send, 1u);
}

TEST(InProcessBus, LateFramesArriveOneCycleLaterInEitherTiming) {
  BusFaults always_late;
  always_late.late_probability = 1.0;
  InProcessBus next(2, 1, always_late);
  next.deliver(0);
  next.port(0).send(frame(0x80), 0);
  next.deliver(1);
  EXPECT_FALSE(has_frame(next.port(1)));
  next.deliver(2);
  EXPECT_TRUE(has_frame(next.port(1)));

  InProcessBus at_send(2, 1, always_late, BusTiming::kAtSend);
  at_send.deliver(0);
  at_send.port(0).send(frame(0x80), 0);
  EXPECT_FALSE(has_frame(at_send.port(1)));
  at_send.deliver(1);
  EXPECT_TRUE(has_frame(at_send.port(1)));
  EXPECT_EQ(at_send.stats().frames_late, 1u);
  EXPECT_EQ(at_send.stats().frames_delivered_at_send, 0u);
}

TEST(InProcessBus, LateShareFollowsTheProbabilityAndTheSeed) {
  BusFaults some_late;
  some_late.late_probability = 0.1;
  auto late_of = [&](std::uint64_t seed) {
    InProcessBus bus(2, seed, some_late);
    for (int k = 0; k < 10'000; ++k) bus.port(0).send(frame(0x80), 0);
    return bus.stats().frames_late;
  };
  EXPECT_NEAR(static_cast<double>(late_of(4)), 1000.0, 100.0);
  EXPECT_EQ(late_of(4), late_of(4));
  EXPECT_NE(late_of(4), late_of(5));
}

}  // namespace
}  // namespace sb::sim
