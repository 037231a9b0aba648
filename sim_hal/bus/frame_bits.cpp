#include "sim_hal/bus/frame_bits.hpp"

#include <array>

namespace sb::sim {
namespace {

// Every frame on the in-process bus is measured, so this runs a few thousand times per simulated
// second: the CRC and the stuffing both go a byte at a time through tables built at compile time
// (a bit at a time it was 3 % of a closed-loop run).

constexpr std::uint32_t kCrc15Poly = 0x4599u;

constexpr std::uint32_t crc15_bit(std::uint32_t crc, std::uint32_t bit) {
  const std::uint32_t next = bit ^ ((crc >> 14) & 1u);
  crc = (crc << 1) & 0x7FFFu;
  return next != 0u ? crc ^ kCrc15Poly : crc;
}

// kCrc15ByteTable[b]: the register after feeding byte b (MSB first) into a zero register. The CRC
// is linear, so feeding byte x into register r is kCrc15ByteTable[(r >> 7) ^ x] ^ (r << 8).
constexpr std::array<std::uint16_t, 256> kCrc15ByteTable = [] {
  std::array<std::uint16_t, 256> t{};
  for (std::uint32_t b = 0; b < 256; ++b) {
    std::uint32_t crc = 0;
    for (int i = 7; i >= 0; --i) crc = crc15_bit(crc, (b >> i) & 1u);
    t[b] = static_cast<std::uint16_t>(crc);
  }
  return t;
}();

constexpr std::uint32_t crc15_byte(std::uint32_t crc, std::uint32_t byte) {
  return (kCrc15ByteTable[((crc >> 7) ^ byte) & 0xFFu] ^ (crc << 8)) & 0x7FFFu;
}

// Bit-stuffing state between bits: the last bit's value and the length of the run it ends (1..4;
// a run of 5 is stuffed at once and the stuff bit starts a run of 1).
struct StuffState {
  std::uint8_t last = 0;
  std::uint8_t run = 1;
};

constexpr int stuff_bit(StuffState& s, std::uint32_t bit) {
  if (bit == s.last) {
    ++s.run;
  } else {
    s.last = static_cast<std::uint8_t>(bit);
    s.run = 1;
  }
  if (s.run == 5) {
    s.last ^= 1u;
    s.run = 1;
    return 1;
  }
  return 0;
}

constexpr int state_index(StuffState s) {
  return s.last * 4 + (s.run - 1);
}

struct StuffStep {
  std::uint8_t next_state = 0;
  std::uint8_t stuff_bits = 0;
};

// kStuffByteTable[state][byte]: the state after a byte's 8 bits (MSB first) and the stuff bits
// they need.
constexpr std::array<std::array<StuffStep, 256>, 8> kStuffByteTable = [] {
  std::array<std::array<StuffStep, 256>, 8> t{};
  for (int state = 0; state < 8; ++state) {
    for (std::uint32_t b = 0; b < 256; ++b) {
      StuffState s{static_cast<std::uint8_t>(state / 4), static_cast<std::uint8_t>(state % 4 + 1)};
      int stuffed = 0;
      for (int i = 7; i >= 0; --i) stuffed += stuff_bit(s, (b >> i) & 1u);
      t[state][b] = {static_cast<std::uint8_t>(state_index(s)), static_cast<std::uint8_t>(stuffed)};
    }
  }
  return t;
}();

// The two running computations over the frame's bits, fed in pieces of 8 bits through the
// tables and in shorter pieces a bit at a time. Neither needs the pieces byte-aligned, so the frame
// never has to be assembled as a bit string.
struct Crc15 {
  std::uint32_t crc = 0;
  void byte(std::uint32_t b) { crc = crc15_byte(crc, b); }
  void bits(std::uint32_t value, int width) {
    for (int i = width - 1; i >= 0; --i) crc = crc15_bit(crc, (value >> i) & 1u);
  }
};

struct Stuffing {
  // SOF is dominant (0), so starting from "last 1, run 1" makes it begin a run of one.
  int state = state_index({1, 1});
  int stuff_bits = 0;
  void byte(std::uint32_t b) {
    const StuffStep step = kStuffByteTable[state][b & 0xFFu];
    state = step.next_state;
    stuff_bits += step.stuff_bits;
  }
  void bits(std::uint32_t value, int width) {
    StuffState s{static_cast<std::uint8_t>(state / 4), static_cast<std::uint8_t>(state % 4 + 1)};
    for (int i = width - 1; i >= 0; --i) stuff_bits += stuff_bit(s, (value >> i) & 1u);
    state = state_index(s);
  }
};

}  // namespace

int can_frame_bits_on_wire(const hal::CanFrame& frame) {
  const int dlc = frame.dlc > 8 ? 8 : frame.dlc;
  // SOF (dominant), 11-bit id, RTR (data frame), IDE (standard id), r0, DLC: 19 bits, fed as
  // two bytes and three bits.
  const std::uint32_t header = ((frame.id & 0x7FFu) << 7) | static_cast<std::uint32_t>(dlc);
  constexpr int kHeaderBits = 1 + 11 + 1 + 1 + 1 + 4;
  Crc15 crc;
  Stuffing stuffing;
  crc.byte(header >> 11);
  crc.byte(header >> 3);
  crc.bits(header & 7u, 3);
  stuffing.byte(header >> 11);
  stuffing.byte(header >> 3);
  stuffing.bits(header & 7u, 3);
  for (int i = 0; i < dlc; ++i) {
    crc.byte(frame.data[i]);
    stuffing.byte(frame.data[i]);
  }
  // The CRC sequence is stuffed too: one byte and seven bits.
  stuffing.byte(crc.crc >> 7);
  stuffing.bits(crc.crc & 0x7Fu, 7);

  constexpr int kCrcBits = 15;
  constexpr int kTrailerBits = 1 + 1 + 1 + 7 + 3;  // CRC delimiter, ACK, ACK delimiter, EOF, IFS
  return kHeaderBits + 8 * dlc + kCrcBits + stuffing.stuff_bits + kTrailerBits;
}

}  // namespace sb::sim
