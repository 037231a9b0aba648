#pragma once
// The one list of FirmwareConfig's fields (firmware/config.hpp): the key each has in a strut-fw
// config file and the range it must lie in. The file reader and the printer both walk it, in the
// style of SimConfig's config_fields (sim_hal/config/sim_config_json.cpp): V has
//   group(name, member, fields)   a nested struct, keys "name.<field>"
//   field(name, member, lo, hi)   a number in [lo, hi]
//   field(name, member)           a bool
// A field missing here is a test failure (test_strut_fw_config counts the struct's members).
// Ranges refuse nonsense (a zero cycle period, a timeout shorter than the period the frames come
// in, a bound of hours); checks between fields are in config_file.cpp.
#include <cstdint>

#include "firmware/config.hpp"
#include "hal/muscle_drive.hpp"

namespace sb::fw::app {

inline constexpr float kConfigMinRest_m = static_cast<float>(hal::kMinRestLength_m);
inline constexpr float kConfigMaxRest_m = static_cast<float>(hal::kMaxRestLength_m);
inline constexpr std::uint32_t kConfigMinTimeout_us = 1'000;
inline constexpr std::uint32_t kConfigMaxTimeout_us = 600'000'000;  // ten minutes

template <class V, class C>
void firmware_config_fields(V& v, C& c) {
  using U = std::uint32_t;
  // Only narrower than the drive's own limits, never wider.
  v.group("rest_length", c.rest_length, [](auto& g, auto& r) {
    g.field("min_m", r.min_m, kConfigMinRest_m, kConfigMaxRest_m);
    g.field("max_m", r.max_m, kConfigMinRest_m, kConfigMaxRest_m);
  });
  v.field("max_target_step_m", c.max_target_step_m, 0.0001f, 0.02f);
  v.field("cycle_period_us", c.cycle_period_us, U{1'000}, U{100'000});
  v.field("status_timeout_us", c.status_timeout_us, kConfigMinTimeout_us, U{10'000'000});
  v.field("face_debounce_samples", c.face_debounce_samples, 1, 100);
  v.field("face_hold_timeout_us", c.face_hold_timeout_us, U{0}, U{60'000'000});
  v.field("face_landing_window_us", c.face_landing_window_us, U{0}, U{60'000'000});
  v.field("goal_timeout_us", c.goal_timeout_us, kConfigMinTimeout_us, U{60'000'000});
  v.field("feedback_timeout_us", c.feedback_timeout_us, kConfigMinTimeout_us, U{10'000'000});
  v.field("sensor_timeout_us", c.sensor_timeout_us, kConfigMinTimeout_us, U{10'000'000});
  v.field("max_rx_frames_per_cycle", c.max_rx_frames_per_cycle, 1, 1024);
  v.group("recovery", c.recovery, [](auto& g, auto& r) {
    g.field("enabled", r.enabled);
    g.field("neutral_rest_length_m", r.neutral_rest_length_m, kConfigMinRest_m, kConfigMaxRest_m);
    g.field("unknown_rest_timeout_us", r.unknown_rest_timeout_us, U{10'000}, kConfigMaxTimeout_us);
    g.field("neutral_timeout_us", r.neutral_timeout_us, U{100'000}, kConfigMaxTimeout_us);
    g.field("guess_timeout_us", r.guess_timeout_us, U{100'000}, kConfigMaxTimeout_us);
    g.field("flop_timeout_us", r.flop_timeout_us, U{100'000}, kConfigMaxTimeout_us);
    g.field("flop_hard_timeout_us", r.flop_hard_timeout_us, U{100'000}, kConfigMaxTimeout_us);
    g.field("flop_fallbacks", r.flop_fallbacks, 1, 100);
    g.field("flop_return_unknown_us", r.flop_return_unknown_us, U{10'000}, kConfigMaxTimeout_us);
    g.field("settled_window_us", r.settled_window_us, U{10'000}, U{10'000'000});
    g.field("settled_tolerance_m", r.settled_tolerance_m, 0.00001f, 0.1f);
    g.field("release_us", r.release_us, U{0}, U{60'000'000});
  });
  v.group("upload", c.upload, [](auto& g, auto& u) {
    g.field("frame_timeout_us", u.frame_timeout_us, U{10'000}, U{60'000'000});
    // The upload_ack signal carrying it is 8 bits wide.
    g.field("block_frames", u.block_frames, 1, 255);
  });
  v.group("command", c.command, [](auto& g, auto& k) {
    g.field("frame_timeout_us", k.frame_timeout_us, U{10'000}, U{60'000'000});
    // The signals carrying it are 16 bits wide.
    g.field("robot_id", k.robot_id, U{0}, U{65'535});
    g.field("challenge_lifetime_us", k.challenge_lifetime_us, U{100'000}, U{60'000'000});
  });
  // The winch ranges span any plausible servo and spool; a zero would divide.
  v.group("drive", c.drive, [](auto& g, auto& d) {
    g.field("spool_radius_m", d.spool_radius_m, 0.001f, 0.1f);
    g.field("gear_ratio", d.gear_ratio, 1.0f, 1000.0f);
    g.field("encoder_counts_per_motor_rev", d.encoder_counts_per_motor_rev, 1.0f, 1'048'576.0f);
    g.field("torque_constant_Nm_per_A", d.torque_constant_Nm_per_A, 0.0001f, 10.0f);
    g.field("motor_rated_current_A", d.motor_rated_current_A, 0.01f, 100.0f);
    g.field("speed_limit_mps", d.speed_limit_mps, 0.001f, 2.0f);
    g.field("sdo_timeout_us", d.sdo_timeout_us, U{1'000}, U{10'000'000});
    g.field("sdo_retries", d.sdo_retries, 0, 10);
    // 0x1017 is a u16 of ms; 0 would switch the heartbeat off, and with it the watch.
    g.field("heartbeat_producer_ms", d.heartbeat_producer_ms, U{10}, U{65'535});
    g.field("heartbeat_consumer_timeout_ms", d.heartbeat_consumer_timeout_ms, U{20}, U{600'000});
    // 0x1016:1 carries the drives' watch in 16 bits of ms.
    g.field("master_heartbeat_ms", d.master_heartbeat_ms, U{10}, U{65'535});
    g.field("master_heartbeat_timeout_ms", d.master_heartbeat_timeout_ms, U{20}, U{65'535});
    g.field("fault_reset_attempts", d.fault_reset_attempts, 0, 100);
    g.field("fault_reset_wait_us", d.fault_reset_wait_us, U{10'000}, U{60'000'000});
    g.field("fault_count_reset_us", d.fault_count_reset_us, U{0}, kConfigMaxTimeout_us);
    g.field("bringup_retry_us", d.bringup_retry_us, U{10'000}, kConfigMaxTimeout_us);
    g.field("bringup_retry_max_us", d.bringup_retry_max_us, U{10'000}, kConfigMaxTimeout_us);
  });
}

}  // namespace sb::fw::app
