// The bus-load figures rest on can_frame_bits_on_wire: it is checked against a plain
// bit-at-a-time reference written from ISO 11898-1 and against frames counted by hand.
#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "sim_hal/bus/frame_bits.hpp"

namespace sb::sim {
namespace {

int reference_bits_on_wire(const hal::CanFrame& frame) {
  std::vector<int> bits;
  auto push = [&bits](std::uint32_t value, int width) {
    for (int i = width - 1; i >= 0; --i) bits.push_back(static_cast<int>((value >> i) & 1u));
  };
  const int dlc = frame.dlc > 8 ? 8 : frame.dlc;
  push(0, 1);
  push(frame.id & 0x7FFu, 11);
  push(0, 3);  // RTR, IDE, r0
  push(static_cast<std::uint32_t>(dlc), 4);
  for (int i = 0; i < dlc; ++i) push(frame.data[i], 8);
  std::uint32_t crc = 0;
  for (const int b : bits) {
    const std::uint32_t next = static_cast<std::uint32_t>(b) ^ ((crc >> 14) & 1u);
    crc = (crc << 1) & 0x7FFFu;
    if (next != 0u) crc ^= 0x4599u;
  }
  push(crc, 15);
  // Transmit with stuffing and count what goes on the wire.
  std::vector<int> wire;
  int run = 0;
  for (const int b : bits) {
    if (!wire.empty() && b == wire.back()) {
      ++run;
    } else {
      run = 1;
    }
    wire.push_back(b);
    if (run == 5) {
      wire.push_back(1 - b);
      run = 1;
    }
  }
  return static_cast<int>(wire.size()) + 13;
}

TEST(FrameBits, AllZeroFrameCountedByHand) {
  // SOF..DLC and the CRC of nothing are 34 dominant bits: a stuff bit after every 5 of them (6),
  // then 13 bits of delimiters, ACK, EOF and intermission.
  hal::CanFrame frame{};
  frame.id = 0;
  frame.dlc = 0;
  EXPECT_EQ(can_frame_bits_on_wire(frame), 34 + 6 + 13);
}

TEST(FrameBits, ShortestAndLongestUnstuffedLengths) {
  hal::CanFrame frame{};
  frame.id = 0x555;  // alternating bits
  frame.dlc = 8;
  for (auto& b : frame.data) b = 0x55;
  const int bits = can_frame_bits_on_wire(frame);
  EXPECT_GE(bits, 34 + 64 + 13);
  EXPECT_LE(bits, 34 + 64 + 13 + 24) << "stuffing adds at most one bit in four after the first";
}

TEST(FrameBits, MatchesTheBitAtATimeReferenceOnRandomFrames) {
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 20000; ++trial) {
    hal::CanFrame frame{};
    frame.id = static_cast<std::uint16_t>(rng() & 0x7FFu);
    frame.dlc = static_cast<std::uint8_t>(rng() % 10);  // 9: more than 8 counts as 8
    // Mostly runs of equal bits, where stuffing happens.
    const bool runs = trial % 2 == 0;
    for (auto& b : frame.data)
      b = runs ? ((rng() % 2) != 0u ? 0xFF : 0x00) : static_cast<std::uint8_t>(rng());
    if (runs && trial % 4 == 0) frame.id = (rng() % 2) != 0u ? 0x7FF : 0x000;
    ASSERT_EQ(can_frame_bits_on_wire(frame), reference_bits_on_wire(frame))
        << "id " << frame.id << " dlc " << int{frame.dlc};
  }
}

}  // namespace
}  // namespace sb::sim
