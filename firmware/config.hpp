#pragma once
// Every tunable number of the strut firmware, in one place, with its unit in its name.
// Defaults follow docs/ARCHITECTURE.md and the paper (100 Hz control, 0.6-1.1 m rest lengths).
#include <cstdint>

#include "hal/can_port.hpp"
#include "hal/drive_mechanics.hpp"
#include "hal/muscle_drive.hpp"

namespace sb::fw {

struct RestLengthLimits {
  float min_m = static_cast<float>(hal::kMinRestLength_m);
  float max_m = static_cast<float>(hal::kMaxRestLength_m);
};

// Recoveries (control/recovery.hpp): what the boards do when a stable situation that no policy
// covers would otherwise hold the robot for ever. The bounds suit 0.2-0.3 m/s motors, where a
// healthy flop takes under 2 s; the stalled-flop bound counts settled time, so it holds for
// slower motors too.
struct RecoveryConfig {
  bool enabled = true;
  // Every muscle's rest length in the neutral shape: SUPERball's undeformed icosahedron at its
  // 50 N pretension (cable 1.5 m * sqrt(3/8) = 0.919 m, less 50 N / 3000 N/m). At that shape every
  // rest on the ground is on a face.
  float neutral_rest_length_m = 0.90f;
  // The state unknown this long, with fresh data, before a recovery starts. Well above the few
  // cycles a healthy landing is unknown for; at 0.5 s rather than 1 s the neutral shape brings a
  // robot tumbling off a face to rest on one sooner (docs/RESULTS.md, stop 12: half the stops
  // over 5 s of the sweeps).
  std::uint32_t unknown_rest_timeout_us = 500'000;
  // Faceless rest: the neutral shape is kept at most this long waiting for a face, then give up.
  std::uint32_t neutral_timeout_us = 10'000'000;
  // A guessed face (two-face rest, ambiguous face) must lead to another face within this, or the
  // next candidate is tried.
  std::uint32_t guess_timeout_us = 3'000'000;
  // A stalled flop: on one face with every live board's drives settled (status frame
  // `drives_settled`) this long, or on one face this long whatever the drives do. Settled, not
  // elapsed, time is what scales with the motors: a slow motor still moving is no stall. An edge
  // tried in recovery gets the same bounds.
  std::uint32_t flop_timeout_us = 1'500'000;
  std::uint32_t flop_hard_timeout_us = 20'000'000;
  // A flop is stalled too when the robot tips onto an edge of its face and falls back onto the
  // whole face this many times without reaching another (seen: 5 s of rocking on the pivots of
  // one face, the drives never settled). Counted on the debounced contact word, so a flicker is
  // no fall-back.
  int flop_fallbacks = 3;
  // A flop failed outright when the robot left its face (the estimate unknown at least this long)
  // and came back onto the same face with no other face between (seen with the 0.3 m/s pool: the
  // best edge's flop flung the robot onto its pivots twice in a row, 6 s without a new face). The
  // next edge is tried at once, as an attempt of the stalled-flop recovery; the faceless-rest
  // recovery that may have put it back has released the shape already.
  std::uint32_t flop_return_unknown_us = 500'000;
  // A board's drives are settled when no muscle's rest length moved more than settled_tolerance_m
  // over the last settled_window_us (at its target, or stalled against the load).
  std::uint32_t settled_window_us = 100'000;
  float settled_tolerance_m = 0.0005f;
  // A stalled flop first moves toward the neutral shape for this long, then tries the next edge.
  std::uint32_t release_us = 1'000'000;
};

// The policy-pool upload over CAN (upload/upload_server.hpp).
struct UploadConfig {
  // An open transfer whose host sends nothing for this long is dropped (abort "timeout"), so a
  // host that died never holds the board.
  std::uint32_t frame_timeout_us = 1'000'000;
  // Most upload_data frames the host may send before it asks for an acknowledgement: a block
  // well inside what a board drains per cycle, beside a cycle's other traffic.
  int block_frames = 16;
};

// The signed commands over CAN (command/command_server.hpp).
struct CommandConfig {
  // A command whose remaining frames (arguments, signature parts) do not arrive within this is
  // dropped with a "timeout" reply; its 18 frames take about 3 ms on a quiet bus.
  std::uint32_t frame_timeout_us = 500'000;
  // The robot this board belongs to, in every signed command's record: a command made for
  // another robot that trusts the same key is refused. Each robot of a lab gets its own.
  std::uint32_t robot_id = 1;
  // A challenge answers one verified command within this long of being drawn; the host needs a
  // query, a signature and ~20 frames, tens of milliseconds. Short, so that frames recorded for
  // a board that missed them are stale by the time anyone could replay them.
  std::uint32_t challenge_lifetime_us = 3'000'000;
};

// The CiA 402 drives on a strut's own drive bus (firmware/drives/cia402): the winch between the
// drive's encoder counts and motor current and the cable's rest length and tension, and the
// CANopen timing the board's master keeps. The winch numbers are floats like every config number
// (the file reader's kinds); the conversions compute in double.
struct DriveConfig {
  float spool_radius_m = static_cast<float>(hal::kSpoolRadius_m);
  float gear_ratio = static_cast<float>(hal::kGearRatio);  // motor turns per spool turn
  float encoder_counts_per_motor_rev = static_cast<float>(hal::kEncoderCountsPerMotorRev);
  float torque_constant_Nm_per_A = static_cast<float>(hal::kTorqueConstant_NmPerA);
  // What 0x6078's per mille refer to; the drive's own 0x6075 must agree (checked at bring-up).
  float motor_rated_current_A = static_cast<float>(hal::kMotorRatedCurrent_A);
  // Profile velocity (0x6081): the training motor's speed.
  float speed_limit_mps = 0.2f;
  // One SDO request's answer must come within this; a timed-out request is tried again this many
  // times (an abort is never retried: the drive said no).
  std::uint32_t sdo_timeout_us = 50'000;
  int sdo_retries = 2;
  // The drives' heartbeat (0x1017), and the board's watch on it: lost after three periods, so one
  // or two frames lost on a loaded bus are no fault.
  std::uint32_t heartbeat_producer_ms = 100;
  std::uint32_t heartbeat_consumer_timeout_ms = 300;
  // The board's own heartbeat on the drive bus, and each drive's watch on it (0x1016:1, u16 ms):
  // a drive whose master is silent this long reacts by 0x6007 (quick stop), so a dead strut-fw
  // leaves no drive enabled at its last target. Three periods, as for the drives' heartbeat.
  std::uint32_t master_heartbeat_ms = 100;
  std::uint32_t master_heartbeat_timeout_ms = 300;
  // A drive in fault gets this many fault resets, one per fault_reset_wait_us; the count starts
  // again once the drive has been operation enabled for fault_count_reset_us.
  int fault_reset_attempts = 3;
  std::uint32_t fault_reset_wait_us = 100'000;
  std::uint32_t fault_count_reset_us = 10'000'000;
  // A drive whose bring-up failed (an SDO abort, a drive not powered yet, a wrong answer) starts
  // it again after bringup_retry_us, the wait doubling after each failure up to
  // bringup_retry_max_us, for as long as it fails: a drive that reboots or is repaired comes back
  // without a board restart, and a bus of failing drives is not flooded.
  std::uint32_t bringup_retry_us = 100'000;
  std::uint32_t bringup_retry_max_us = 5'000'000;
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

  // An endcap sensor that misses readings (no answer in its period) keeps its last valid one
  // this long, three cycles: a missed sample is no fault, a sensor silent for longer is.
  std::uint32_t sensor_timeout_us = 30'000;

  // Received frames handled per step: everything a port queues in a cycle, so no frame waits a
  // cycle to be aged. Bounded, so is the step time (docs/RESULTS.md: the cost per frame); what is
  // left over waits for the next cycle and is counted (StrutTelemetry::rx_bound_cycles).
  int max_rx_frames_per_cycle = static_cast<int>(hal::kRxQueueFrames);

  RecoveryConfig recovery{};

  UploadConfig upload{};

  CommandConfig command{};

  DriveConfig drive{};
};

}  // namespace sb::fw
