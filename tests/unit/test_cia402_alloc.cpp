// Proves the CiA 402 master adds no heap use to the control cycle: this binary counts global
// operator new/delete around on_frame() and step() over a whole bring-up (with failed ones
// retried, and quick stops by SDO meanwhile), a run with faults, EMCYs and quick stops, answered
// by a fixed-size responder.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "firmware/drives/cia402/cia402_drive_bank.hpp"
#include "tests/unit/counting_allocator.hpp"
#include "tests/unit/firmware_fakes.hpp"

namespace sb::fw::cia402 {
namespace {

// Answers every SDO request with success (uploads: a CiA 402 servo with CSP and the config's
// rated current) and every SYNC with TPDOs whose statusword follows the controlword.
void answer(const hal::CanFrame& f, fw::test::FrameRing<512>& out, std::uint16_t& sw, int i) {
  if (f.id >= 0x601 && f.id <= 0x604) {
    hal::CanFrame r;
    r.id = static_cast<std::uint16_t>(f.id - 0x80);
    r.dlc = 8;
    r.data = f.data;
    const int index = f.data[1] | f.data[2] << 8;
    if (f.id == 0x603 && index == 0x6081 && i < 200) {
      // Node 3 refuses its profile velocity for the first 2 s: failed bring-ups, retried.
      r.data[0] = 0x80;
      const std::uint32_t code = 0x0800'0000;
      for (int b = 0; b < 4; ++b) r.data[4 + b] = static_cast<std::uint8_t>(code >> (8 * b));
    } else if ((f.data[0] & 0xE0) == 0x40) {
      r.data[0] = 0x43;
      const std::uint32_t v = index == 0x1000 ? 0x00020192u : index == 0x6502 ? 0x85u : 4000u;
      for (int b = 0; b < 4; ++b) r.data[4 + b] = static_cast<std::uint8_t>(v >> (8 * b));
    } else if ((f.data[0] & 0xE0) == 0x20) {
      r.data[0] = 0x60;
    } else {
      return;
    }
    out.push(r);
  } else if (f.id >= 0x201 && f.id <= 0x204) {
    const int cw = f.data[0] | f.data[1] << 8;
    if (cw == 0x06) sw = 0x0231;
    if (cw == 0x07) sw = 0x0233;
    if (cw == 0x0F) sw = 0x0237;
    if (cw == 0x02) sw = 0x0250;
    if (cw == 0x80) sw = 0x0250;
  } else if (f.id == 0x080) {
    for (int k = 0; k < 4; ++k) {
      hal::CanFrame t;
      t.id = static_cast<std::uint16_t>(0x181 + k);
      t.dlc = 8;
      const std::uint16_t s = (i % 500 == 250 && k == 1) ? 0x0218 : sw;
      t.data = {static_cast<std::uint8_t>(s),
                static_cast<std::uint8_t>(s >> 8),
                0x00,
                0x80,
                0x1D,
                0x00,
                0x10,
                0x00};
      out.push(t);
    }
    for (int k = 0; k < 4; ++k) {
      hal::CanFrame h;
      h.id = static_cast<std::uint16_t>(0x701 + k);
      h.dlc = 1;
      h.data[0] = 0x05;
      out.push(h);
    }
  }
}

TEST(Cia402NoAllocation, BringupRunFaultsAndQuickStopNeverAllocate) {
  fw::test::FakeClock clock;
  fw::test::FakeCanPort port;
  Cia402DriveBank bank(clock, DriveConfig{}, RestLengthLimits{}, 100'000);
  fw::test::FrameRing<512> replies;
  std::uint16_t sw = 0x0250;
  char line[200];
  ::sb::test::alloc::allocations = 0;
  for (int i = 0; i < 5000; ++i) {
    ::sb::test::alloc::counting = true;
    hal::CanFrame f;
    while (replies.pop(f)) bank.on_frame(f);
    if (i % 300 == 100) {
      hal::CanFrame emcy;
      emcy.id = 0x082;
      emcy.dlc = 8;
      emcy.data[0] = static_cast<std::uint8_t>(i % 2 == 0 ? 0x10 : 0x00);
      bank.on_frame(emcy);
    }
    for (int k = 0; k < 4; ++k)
      bank.drive(k).command_rest_length(0.7f + 0.0001f * static_cast<float>(i % 100));
    // Quick stops while node 3's bring-up fails (by SDO to it) and while all run (by RPDO).
    bank.step(clock.now_us(), i % 1000 > 900 || (i > 100 && i < 150), port);
    for (int k = 0; k < 4; ++k) (void)bank.drive(k).feedback();
    bank.describe(line, sizeof line);
    ::sb::test::alloc::counting = false;
    for (std::size_t s = 0; s < port.sent.size(); ++s) answer(port.sent[s], replies, sw, i);
    port.sent.clear();
    clock.advance_us(10'000);
  }
  EXPECT_EQ(::sb::test::alloc::allocations.load(), 0);
  EXPECT_FALSE(bank.status().failed) << "node 3 came up once it stopped refusing";
  EXPECT_GT(bank.status().quick_stops_by_sdo, 0u) << "and got its quick stop by SDO";
  EXPECT_GT(bank.status().sync_sent, 4000u) << "it did run";
  EXPECT_GT(bank.status().drives[1].faults, 0u) << "and saw faults";
}

}  // namespace
}  // namespace sb::fw::cia402
