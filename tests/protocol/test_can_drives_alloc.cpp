// Proves the CAN drive bank and endcap sensor pair add no heap use to the control step: this
// binary counts global operator new/delete while a StrutNode runs on them for thousands of cycles
// with feedback, sensor readings and garbage arriving.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "firmware/drives/can_endcap_sensor_pair.hpp"
#include "firmware/drives/can_muscle_drive_bank.hpp"
#include "firmware/drives/frame_fanout.hpp"
#include "firmware/strut_node.hpp"
#include "tests/unit/counting_allocator.hpp"
#include "tests/unit/firmware_fakes.hpp"

namespace sb::fw::test {
namespace {

TEST(CanDrivesNoAllocation, StepFlushAndFeedbackNeverAllocate) {
  FakeClock clock;
  FakeCanPort can;
  FakeStore store;
  CanMuscleDriveBank drives(0, clock);
  CanEndcapSensorPair endcaps(0, clock);
  FrameFanout<2> sink({&drives, &endcaps});
  PoolTargets targets{};
  for (auto& kind : targets) kind.fill(0.85f);
  StrutNode node(
      0, StrutHardware{can, clock, drives.drive_pointers(), endcaps.sensor_pointers(), store},
      make_pool(1, targets));
  node.set_frame_sink(&sink);
  can.clock = &clock;  // stamps the queued frames, as a port does

  ::sb::test::alloc::allocations = 0;
  ::sb::test::alloc::counting = true;
  node.init();
  for (int i = 0; i < 5000; ++i) {
    hal::CanFrame f;
    const float len = 0.7f + 0.0001f * static_cast<float>(i % 1000);
    if (i % 50 != 7) {
      proto::encode(proto::MuscleRestLengthMsg{.strut = 0, .rest_length_m = {len, len, len, len}},
                    f);
      can.rx.push(f);
    }
    if (i % 5 == 0) {
      proto::encode(proto::MuscleTensionMsg{.strut = 0, .tension_N = {50, 60, 70, 80}}, f);
      can.rx.push(f);
    }
    if (i % 300 < 280) {
      proto::encode(
          proto::EndcapContactsMsg{
              .strut = 0, .contact_lo = (i / 40) % 2 == 0, .valid_lo = true, .valid_hi = true},
          f);
      can.rx.push(f);
    }
    hal::CanFrame junk = f;
    junk.dlc = 1;
    can.rx.push(junk);
    clock.advance_us(10'000);
    node.step();
    drives.flush(can);
    can.sent.clear();
  }
  ::sb::test::alloc::counting = false;
  EXPECT_EQ(::sb::test::alloc::allocations.load(), 0);
  EXPECT_GT(drives.stats().setpoints_sent, 4000u);
  EXPECT_GT(endcaps.stats().frames, 4000u);
  EXPECT_GT(endcaps.stats().rejected_frames, 0u);
}

}  // namespace
}  // namespace sb::fw::test
