#include "firmware/drives/cia402/bringup_sequence.hpp"

#include <span>

#include "firmware/drives/cia402/drive_bus_map.hpp"

namespace sb::fw::cia402 {
namespace {

// Device type 0x1000's low 16 bits are the device profile number.
constexpr std::uint32_t kProfileNumberMask = 0xFFFF;
// 0x6075 must agree with the config's rated current within this (the drives round to mA).
constexpr double kRatedCurrentTolerance = 0.01;

constexpr int kFixedSteps = 13;

BringupStep nmt(canopen::NmtCommand c) {
  BringupStep s;
  s.action = BringupAction::kNmt;
  s.nmt = c;
  return s;
}
BringupStep up(std::uint16_t index, std::uint8_t sub, BringupCheck check) {
  BringupStep s;
  s.action = BringupAction::kUpload;
  s.index = index;
  s.sub = sub;
  s.check = check;
  return s;
}
BringupStep down(std::uint16_t index, std::uint8_t sub, std::uint8_t size, std::uint32_t value) {
  BringupStep s;
  s.action = BringupAction::kDownload;
  s.index = index;
  s.sub = sub;
  s.size = size;
  s.value = value;
  return s;
}

BringupStep fixed_step(int i, const BringupPlan& p) {
  switch (i) {
    case 0:
      return nmt(canopen::NmtCommand::kEnterPreOperational);
    case 1:
      return up(canopen::kObjDeviceType, 0, BringupCheck::kDeviceType);
    case 2:
      return up(kObjSupportedDriveModes, 0, BringupCheck::kDriveModes);
    case 3:
      return up(kObjMotorRatedCurrent, 0, BringupCheck::kRatedCurrent);
    case 4:
      return down(kObjModesOfOperation, 0, 1,
                  static_cast<std::uint8_t>(static_cast<std::int8_t>(p.mode)));
    case 5:
      return down(kObjProfileVelocity, 0, 4, p.profile_velocity);
    case 6:
      return down(kObjSoftwarePositionLimit, 1, 4, static_cast<std::uint32_t>(p.limits.min_counts));
    case 7:
      return down(kObjSoftwarePositionLimit, 2, 4, static_cast<std::uint32_t>(p.limits.max_counts));
    case 8:
      return down(kObjQuickStopOption, 0, 2, static_cast<std::uint16_t>(kQuickStopRampThenDisable));
    case 9:
      return down(kObjFaultReactionOption, 0, 2,
                  static_cast<std::uint16_t>(kFaultReactionQuickStopRamp));
    case 10:
      return down(canopen::kObjProducerHeartbeatTime, 0, 2, p.heartbeat_ms);
    case 11:
      // Sub 0 (the number of entries) is the drive's own, read-only on most drives: not written.
      return down(canopen::kObjConsumerHeartbeatTime, 1, 4, p.consumer_heartbeat);
    default:
      return down(kObjAbortConnectionOption, 0, 2,
                  static_cast<std::uint16_t>(static_cast<std::int16_t>(kAbortConnectionReaction)));
  }
}

// CiA 301's order for mapping a PDO: invalidate it (COB-ID bit 31), no entries (sub 0 = 0), the
// entries, their count, the transmission type, then the COB-ID valid again.
constexpr int pdo_steps(std::size_t entries) {
  return static_cast<int>(entries) + 5;
}
BringupStep pdo_step(int i, std::uint16_t comm, std::uint16_t map, std::uint16_t cob,
                     std::span<const PdoEntry> entries) {
  const int n = static_cast<int>(entries.size());
  if (i == 0) return down(comm, 1, 4, canopen::kPdoCobIdInvalid | cob);
  if (i == 1) return down(map, 0, 1, 0);
  if (i < n + 2) {
    const PdoEntry& e = entries[static_cast<std::size_t>(i - 2)];
    return down(map, static_cast<std::uint8_t>(i - 1), 4,
                canopen::pdo_map_entry(e.index, e.sub, e.bits));
  }
  if (i == n + 2) return down(map, 0, 1, static_cast<std::uint32_t>(n));
  if (i == n + 3) return down(comm, 2, 1, canopen::kPdoTransmissionSyncEvery);
  return down(comm, 1, 4, cob);
}

}  // namespace

BringupPlan make_bringup_plan(std::uint8_t node, const DriveConfig& drive,
                              const RestLengthLimits& limits) {
  const DriveUnits u = drive_units(drive);
  BringupPlan p;
  p.node = node;
  p.profile_velocity = speed_to_counts_per_s(static_cast<double>(drive.speed_limit_mps), u);
  p.limits = position_limits(limits, u);
  p.heartbeat_ms = static_cast<std::uint16_t>(
      drive.heartbeat_producer_ms > 0xFFFF ? 0xFFFF : drive.heartbeat_producer_ms);
  const std::uint32_t watch_ms =
      drive.master_heartbeat_timeout_ms > 0xFFFF ? 0xFFFF : drive.master_heartbeat_timeout_ms;
  p.consumer_heartbeat = static_cast<std::uint32_t>(kMasterNodeId) << 16 | watch_ms;
  return p;
}

int bringup_step_count() {
  return kFixedSteps + pdo_steps(kRpdo1Map.size()) + pdo_steps(kTpdo1Map.size()) + 1;
}

BringupStep bringup_step(int i, const BringupPlan& p) {
  if (i < 0) return BringupStep{};
  if (i < kFixedSteps) return fixed_step(i, p);
  i -= kFixedSteps;
  if (i < pdo_steps(kRpdo1Map.size())) {
    return pdo_step(i, canopen::kObjRpdoCommBase, canopen::kObjRpdoMappingBase,
                    static_cast<std::uint16_t>(canopen::kCobRpdo1Base + p.node), kRpdo1Map);
  }
  i -= pdo_steps(kRpdo1Map.size());
  if (i < pdo_steps(kTpdo1Map.size())) {
    return pdo_step(i, canopen::kObjTpdoCommBase, canopen::kObjTpdoMappingBase,
                    static_cast<std::uint16_t>(canopen::kCobTpdo1Base + p.node), kTpdo1Map);
  }
  i -= pdo_steps(kTpdo1Map.size());
  if (i == 0) return nmt(canopen::NmtCommand::kStart);
  return BringupStep{};
}

BringupVerdict judge_upload(BringupCheck check, std::uint32_t value, const DriveConfig& drive,
                            BringupPlan& plan) {
  switch (check) {
    case BringupCheck::kNone:
      break;
    case BringupCheck::kDeviceType:
      if ((value & kProfileNumberMask) != (canopen::kDeviceTypeCia402Servo & kProfileNumberMask))
        return BringupVerdict::kNotCia402;
      break;
    case BringupCheck::kDriveModes:
      if ((value & (kSupportsCyclicSyncPosition | kSupportsProfilePosition)) == 0)
        return BringupVerdict::kNoPositionMode;
      plan.mode = (value & kSupportsCyclicSyncPosition) != 0 ? Mode::kCyclicSyncPosition
                                                             : Mode::kProfilePosition;
      break;
    case BringupCheck::kRatedCurrent: {
      const double want_mA = static_cast<double>(drive.motor_rated_current_A) * 1000.0;
      const double diff = static_cast<double>(value) - want_mA;
      if (diff > want_mA * kRatedCurrentTolerance || -diff > want_mA * kRatedCurrentTolerance)
        return BringupVerdict::kRatedCurrentMismatch;
      break;
    }
  }
  return BringupVerdict::kOk;
}

}  // namespace sb::fw::cia402
