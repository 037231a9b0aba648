#pragma once
// Unpredictable bytes: what a board draws its signed-command challenges from
// (firmware/command/command_server.hpp), so that nothing recorded earlier can answer one. An
// interface, so the firmware does not depend on the kernel (hal/linux has getrandom; the
// simulator and the tests have seeded sources, which are reproducible and not secret).
#include <cstdint>
#include <span>

namespace sb::hal {

class Entropy {
 public:
  virtual ~Entropy() = default;
  // Fills `out`, or returns false (and the board refuses what needs fresh bytes). Never blocks:
  // called from the control step.
  virtual bool fill(std::span<std::uint8_t> out) = 0;
};

}  // namespace sb::hal
