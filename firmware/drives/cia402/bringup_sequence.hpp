#pragma once
// What the board does to bring one CiA 402 drive up, step by step: the NMT commands and the SDO
// transfers with their objects and values, in order (docs in firmware/drives/README.md). The bank
// runs it one step at a time, spread over control cycles; this file only says what the steps are
// and how an uploaded value is judged.
#include <cstdint>

#include "firmware/config.hpp"
#include "firmware/drives/cia402/canopen.hpp"
#include "firmware/drives/cia402/cia402_profile.hpp"
#include "firmware/drives/cia402/drive_units.hpp"

namespace sb::fw::cia402 {

enum class BringupAction : std::uint8_t { kNmt, kUpload, kDownload, kDone };

// What an upload's value is checked for.
enum class BringupCheck : std::uint8_t { kNone, kDeviceType, kDriveModes, kRatedCurrent };

struct BringupStep {
  BringupAction action = BringupAction::kDone;
  canopen::NmtCommand nmt = canopen::NmtCommand::kEnterPreOperational;
  std::uint16_t index = 0;
  std::uint8_t sub = 0;
  std::uint8_t size = 0;  // bytes of a download
  std::uint32_t value = 0;
  BringupCheck check = BringupCheck::kNone;
};

// The values the steps write: fixed by the config, except the mode, which 0x6502 decides.
struct BringupPlan {
  std::uint8_t node = 1;
  Mode mode = Mode::kProfilePosition;
  std::uint32_t profile_velocity = 0;  // counts/s
  PositionLimits limits{};
  std::uint16_t heartbeat_ms = 0;
  // 0x1016:1: the board's node id in bits 16..23, the drive's watch on it in ms in bits 0..15.
  std::uint32_t consumer_heartbeat = 0;
};

// 0x6007 as the board writes it: quick stop, so a drive whose master died ramps the cable to
// standstill on its own quick-stop ramp and then (0x605A = 2) switches on disabled, the way an
// e-stop stops it. Disable voltage (2) would drop the load at speed, a fault (1) would need a
// fault reset by a master that is gone.
inline constexpr AbortConnectionOption kAbortConnectionReaction = AbortConnectionOption::kQuickStop;

BringupPlan make_bringup_plan(std::uint8_t node, const DriveConfig& drive,
                              const RestLengthLimits& limits);

// Step i (0-based); kDone past the last.
BringupStep bringup_step(int i, const BringupPlan& plan);
int bringup_step_count();

enum class BringupVerdict : std::uint8_t {
  kOk,
  kNotCia402,
  kNoPositionMode,
  kRatedCurrentMismatch
};

// Judges an upload's value; a drive-modes upload also chooses the plan's mode (cyclic
// synchronous position where offered, else profile position; neither fails).
BringupVerdict judge_upload(BringupCheck check, std::uint32_t value, const DriveConfig& drive,
                            BringupPlan& plan);

}  // namespace sb::fw::cia402
