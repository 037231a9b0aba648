#pragma once
// An endcap's contact (pressure) sensor, sampled once per control cycle.
#include <cstdint>

namespace sb::hal {

struct ContactReading {
  bool in_contact = false;
  bool valid = false;  // false when the sensor has not answered (unplugged, no fresh sample)
  std::uint64_t stamp_us = 0;
};

class EndcapSensor {
 public:
  virtual ~EndcapSensor() = default;
  virtual ContactReading read() const = 0;
};

}  // namespace sb::hal
