#pragma once
// Every tunable number of the strut firmware, in one place, with its unit in its name.
// Defaults follow docs/ARCHITECTURE.md and the paper (100 Hz control, 0.6-1.1 m rest lengths).
#include <cstdint>

namespace sb::fw {

struct RestLengthLimits {
  float min_m = 0.6f;
  float max_m = 1.1f;
};

struct FirmwareConfig {
  RestLengthLimits rest_length{};

  // Largest change of a muscle's commanded rest length per control cycle. Above the fastest motor
  // (0.3 m/s = 3 mm per cycle) so it never slows a healthy policy; it bounds a wild target.
  float max_target_step_m = 0.005f;

  std::uint32_t cycle_period_us = 10'000;

  // A strut's contact bits are unknown when its last status frame is older than this.
  std::uint32_t status_timeout_us = 50'000;

  // A contact pattern must be seen on this many consecutive cycles before the face estimator uses
  // it, so a bouncing endcap does not flip the state.
  int face_debounce_samples = 3;

  // Airborne (no contacts) or incomplete contact data: the last face is kept this long, then it
  // becomes unknown.
  std::uint32_t face_hold_timeout_us = 1'000'000;

  // Brief landings (face_estimator.hpp): an unknown state takes a face that was the only one fully
  // in contact in face_debounce_samples raw samples while unknown, each within this of the one
  // before.
  std::uint32_t face_landing_window_us = 2'000'000;

  // The navigator's goal frame is ignored when older than this.
  std::uint32_t goal_timeout_us = 500'000;

  // A drive's feedback is missing when it is invalid or older than this.
  std::uint32_t feedback_timeout_us = 100'000;

  // Received frames handled per step; the rest wait for the next cycle (bounded step time).
  int max_rx_frames_per_cycle = 64;
};

}  // namespace sb::fw
