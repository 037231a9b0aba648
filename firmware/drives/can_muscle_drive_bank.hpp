#pragma once
// The four muscle drives of one strut when the motor drives sit on the CAN bus (real drives, or
// the virtual robot in hardware-in-the-loop).
//
// Commands are only stored: flush() sends them as ONE muscle_setpoint frame per control cycle,
// so a strut costs the bus one frame for its four muscles. Feedback arrives as the strut's
// muscle_rest_length and muscle_tension frames, which StrutNode hands over through FrameSink; each
// drive's feedback carries the frame's receive stamp (the port's clock, which is the one StrutNode
// judges staleness with) and turns invalid when no rest-length frame has arrived for
// stale_after_us.
//
// No heap, no exceptions, no blocking: every call is bounded and flush() never waits for the bus.
#include <array>
#include <cstdint>

#include "firmware/common/freshness.hpp"
#include "firmware/protocol/frame_sink.hpp"
#include "firmware/protocol/messages.hpp"
#include "firmware/topology/ownership.hpp"
#include "hal/can_port.hpp"
#include "hal/clock.hpp"
#include "hal/muscle_drive.hpp"

namespace sb::fw {

enum class FlushResult : std::uint8_t {
  kSent,
  kNotReady,    // a muscle has neither a target nor valid feedback: nothing sensible to send
  kSendFailed,  // the port refused the frame (queue full, bus off, interface down)
};

struct CanDriveBankStats {
  std::uint32_t setpoints_sent = 0;
  std::uint32_t send_failures = 0;
  std::uint32_t not_ready = 0;
  std::uint32_t rest_length_frames = 0;
  std::uint32_t tension_frames = 0;
  std::uint32_t rejected_frames = 0;  // this strut's feedback ids, but malformed (too short)
};

class CanMuscleDriveBank final : public FrameSink {
 public:
  // Matches FirmwareConfig::feedback_timeout_us: the drive turns invalid when the node would
  // call it stale anyway, so the guard falls back to the last command rather than old feedback.
  static constexpr std::uint32_t kDefaultStaleAfter_us = 100'000;

  CanMuscleDriveBank(int strut, const hal::Clock& clock,
                     std::uint32_t stale_after_us = kDefaultStaleAfter_us);
  CanMuscleDriveBank(const CanMuscleDriveBank&) = delete;
  CanMuscleDriveBank& operator=(const CanMuscleDriveBank&) = delete;

  // drive(k) moves cable topo::kStrutMuscles[strut][k], signal rest_length_k of the frames.
  hal::MuscleDrive& drive(int k) { return drives_[k]; }
  const hal::MuscleDrive& drive(int k) const { return drives_[k]; }
  // For StrutHardware::drives.
  std::array<hal::MuscleDrive*, topo::kMusclesPerStrut> drive_pointers();

  // Takes this strut's feedback frames; every other frame is ignored.
  void on_frame(const hal::CanFrame& frame) override;

  // Sends this cycle's setpoint frame. A muscle that was never commanded is sent its measured rest
  // length (stay where you are) if it lies within the drive's travel; if one has neither a
  // target nor such a length, nothing is sent (kNotReady).
  FlushResult flush(hal::CanPort& port);

  // The frame flush() would send; false when not ready.
  bool setpoint_frame(hal::CanFrame& out) const;

  int strut() const { return strut_; }
  const CanDriveBankStats& stats() const { return stats_; }

 private:
  class Drive final : public hal::MuscleDrive {
   public:
    void command_rest_length(float target_m) override;
    hal::MuscleFeedback feedback() const override;

    const CanMuscleDriveBank* bank = nullptr;
    float target_m = 0.0f;
    bool has_target = false;
    bool heard = false;  // a rest-length frame has arrived
    float rest_length_m = 0.0f;
    float tension_N = 0.0f;
    std::uint64_t stamp_us = 0;
  };

  int strut_;
  const hal::Clock& clock_;
  std::uint32_t stale_after_us_;
  std::uint16_t rest_length_id_;
  std::uint16_t tension_id_;
  std::array<Drive, topo::kMusclesPerStrut> drives_{};
  CanDriveBankStats stats_{};
};

}  // namespace sb::fw
