#pragma once
// A strut's inertial measurement unit: on the strut's own board (SPI/I2C), not on the robot bus.
// Axes are the sensor's as mounted on the strut; a backend applies its mount matrix, if any.
#include <array>
#include <cstdint>

namespace sb::hal {

struct ImuSample {
  // Specific force (acceleration minus gravity: +g upwards at rest), the accelerometer's reading.
  std::array<float, 3> accel_mps2{};
  std::array<float, 3> rate_radps{};  // angular rate, right hand about each axis
  std::uint64_t stamp_us = 0;         // when it was measured, on the board's monotonic clock
  bool valid = false;                 // false when the part did not answer or read out of range
};

class Imu {
 public:
  virtual ~Imu() = default;
  // The latest sample; never waits for a new one.
  virtual ImuSample read() const = 0;
};

}  // namespace sb::hal
