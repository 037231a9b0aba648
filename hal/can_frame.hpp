#pragma once
// A classic CAN frame: 11-bit identifier, up to 8 data bytes.
#include <array>
#include <cstdint>

namespace sb::hal {

inline constexpr std::uint16_t kMaxStandardId = 0x7FF;
inline constexpr std::uint8_t kMaxDataBytes = 8;

struct CanFrame {
  std::uint16_t id = 0;
  std::uint8_t dlc = 0;
  std::array<std::uint8_t, kMaxDataBytes> data{};
  std::uint64_t timestamp_us = 0;  // receive time on the port's clock; 0 on frames being sent

  constexpr bool operator==(const CanFrame& o) const {
    if (id != o.id || dlc != o.dlc) return false;
    for (int i = 0; i < dlc; ++i) {
      if (data[i] != o.data[i]) return false;
    }
    return true;
  }
};

}  // namespace sb::hal
