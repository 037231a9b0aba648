#pragma once
// One muscle's motor drive: it takes a target rest length and moves the cable toward it at its own
// speed limit; it reports what the cable is doing.
#include <cstdint>

namespace sb::hal {

// The travel of SUPERball's muscles: the shortest and longest rest length a drive can reel to
// (NTRT's Iscen controller). The firmware's limits (fw::RestLengthLimits) and the virtual
// winches (sim::MotorConfig) both default to it.
inline constexpr double kMinRestLength_m = 0.6;
inline constexpr double kMaxRestLength_m = 1.1;

// A rest length a drive can have (NaN is none): a report outside it is forged or garbled.
constexpr bool within_travel(float rest_length_m) {
  return rest_length_m >= static_cast<float>(kMinRestLength_m) &&
         rest_length_m <= static_cast<float>(kMaxRestLength_m);
}

struct MuscleFeedback {
  float rest_length_m = 0.0f;
  float length_m = 0.0f;
  float tension_N = 0.0f;
  bool stalled = false;  // the motor is holding against a tension above its stall limit
  bool valid = false;    // false until the drive has reported at least once
  std::uint64_t stamp_us = 0;
};

class MuscleDrive {
 public:
  virtual ~MuscleDrive() = default;
  virtual void command_rest_length(float target_m) = 0;
  virtual MuscleFeedback feedback() const = 0;
};

}  // namespace sb::hal
