#pragma once
// The two endcap contact sensors of one strut when their readings come over the CAN bus (sensor
// boards, or the virtual robot in hardware-in-the-loop) instead of from wires on the board.
//
// StrutNode hands this strut's endcap_contacts frames over through FrameSink (it sets the filter
// for them only when a sink is attached before init()). A reading is valid while its latest frame
// said so and is younger than stale_after_us, so a silent sensor board makes the strut hold.
#include <array>
#include <cstdint>

#include "firmware/protocol/frame_sink.hpp"
#include "hal/clock.hpp"
#include "hal/endcap_sensor.hpp"

namespace sb::fw {

inline constexpr int kEndcapsPerPair = 2;

struct CanEndcapPairStats {
  std::uint32_t frames = 0;
  std::uint32_t rejected_frames = 0;  // this strut's id, but malformed (too short)
};

class CanEndcapSensorPair final : public FrameSink {
 public:
  // The freshness StrutNode asks of the other boards' contact bits (status_timeout_us): five
  // missed 10 ms samples.
  static constexpr std::uint32_t kDefaultStaleAfter_us = 50'000;

  CanEndcapSensorPair(int strut, const hal::Clock& clock,
                      std::uint32_t stale_after_us = kDefaultStaleAfter_us);
  CanEndcapSensorPair(const CanEndcapSensorPair&) = delete;
  CanEndcapSensorPair& operator=(const CanEndcapSensorPair&) = delete;

  // sensor(0) is endcap node 2*strut (contact_lo), sensor(1) node 2*strut + 1 (contact_hi).
  const hal::EndcapSensor& sensor(int e) const { return sensors_[e]; }
  // For StrutHardware::endcaps.
  std::array<hal::EndcapSensor*, kEndcapsPerPair> sensor_pointers();

  // Takes this strut's endcap_contacts frames; every other frame is ignored.
  void on_frame(const hal::CanFrame& frame) override;

  int strut() const { return strut_; }
  std::uint8_t last_sequence() const { return sequence_; }
  const CanEndcapPairStats& stats() const { return stats_; }

 private:
  class Sensor final : public hal::EndcapSensor {
   public:
    hal::ContactReading read() const override;

    const CanEndcapSensorPair* pair = nullptr;
    bool in_contact = false;
    bool reported_valid = false;
    bool heard = false;
    std::uint64_t stamp_us = 0;
  };

  int strut_;
  const hal::Clock& clock_;
  std::uint32_t stale_after_us_;
  std::uint16_t id_;
  std::array<Sensor, kEndcapsPerPair> sensors_{};
  std::uint8_t sequence_ = 0;
  CanEndcapPairStats stats_{};
};

}  // namespace sb::fw
