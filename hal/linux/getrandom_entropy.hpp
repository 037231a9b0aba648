#pragma once
// hal::Entropy from the kernel's getrandom(2) without blocking: before the kernel's pool is
// initialised at boot it fails, and the board refuses signed commands until it is (a board
// that cannot draw an unpredictable challenge must not take any command).
#include "hal/entropy.hpp"

namespace sb::hal {

class GetrandomEntropy final : public Entropy {
 public:
  bool fill(std::span<std::uint8_t> out) override;
};

}  // namespace sb::hal
