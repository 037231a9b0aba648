#include "sim_hal/bus/frame_bits.hpp"

#include <array>

namespace sb::sim {
namespace {

constexpr int kMaxStuffableBits = 1 + 11 + 3 + 4 + 64 + 15;

struct BitString {
  std::array<std::uint8_t, kMaxStuffableBits> bits{};
  int size = 0;
  void push(std::uint32_t value, int width) {
    for (int i = width - 1; i >= 0; --i)
      bits[size++] = static_cast<std::uint8_t>((value >> i) & 1u);
  }
};

// CRC-15/CAN, polynomial 0x4599, over the unstuffed bits from SOF to the end of the data field.
std::uint32_t crc15(const BitString& s) {
  std::uint32_t crc = 0;
  for (int i = 0; i < s.size; ++i) {
    const std::uint32_t next = s.bits[i] ^ ((crc >> 14) & 1u);
    crc = (crc << 1) & 0x7FFFu;
    if (next != 0u) crc ^= 0x4599u;
  }
  return crc;
}

}  // namespace

int can_frame_bits_on_wire(const hal::CanFrame& frame) {
  BitString s;
  s.push(0, 1);                   // SOF (dominant)
  s.push(frame.id & 0x7FFu, 11);  // identifier
  s.push(0, 1);                   // RTR: data frame
  s.push(0, 1);                   // IDE: standard id
  s.push(0, 1);                   // r0
  const int dlc = frame.dlc > 8 ? 8 : frame.dlc;
  s.push(static_cast<std::uint32_t>(dlc), 4);
  for (int i = 0; i < dlc; ++i) s.push(frame.data[i], 8);
  s.push(crc15(s), 15);

  // A stuff bit follows every run of five equal bits, and itself starts the next run.
  int stuff_bits = 0;
  int run = 1;
  std::uint8_t last = s.bits[0];
  for (int i = 1; i < s.size; ++i) {
    if (s.bits[i] == last) {
      ++run;
    } else {
      last = s.bits[i];
      run = 1;
    }
    if (run == 5) {
      ++stuff_bits;
      last = static_cast<std::uint8_t>(last ^ 1u);
      run = 1;
    }
  }
  constexpr int kTrailerBits = 1 + 1 + 1 + 7 + 3;
  return s.size + stuff_bits + kTrailerBits;
}

}  // namespace sb::sim
