#include "sim_hal/canopen/virtual_cia402_drive.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

namespace sb::sim {

namespace co = fw::canopen;
namespace c402 = fw::cia402;
using c402::State;
using co::SdoAbort;

namespace {

constexpr std::uint16_t kEmcyNoError = 0x0000;        // error reset
constexpr std::uint16_t kEmcyPdoLength = 0x8210;      // PDO not processed: length error
constexpr std::uint16_t kEmcyHeartbeatLost = 0x8130;  // life guard / heartbeat error
constexpr std::uint8_t kErrorRegisterGeneric = 0x01;
constexpr std::uint32_t kVendorId = 0x0000'0000;  // none assigned: a simulated device
constexpr std::uint32_t kProductCode = 0x0000'0402;
constexpr std::uint32_t kRevision = 0x0001'0000;
constexpr const char* kDeviceName = "SUPERball virtual CiA 402 drive";

// CiA 301 table 48: the error register's bit for an error code's class.
std::uint8_t error_register_for(std::uint16_t code) {
  std::uint8_t reg = kErrorRegisterGeneric;
  switch (code >> 12) {
    case 0x2:
      reg |= 1u << 1;
      break;  // current
    case 0x3:
      reg |= 1u << 2;
      break;  // voltage
    case 0x4:
      reg |= 1u << 3;
      break;  // temperature
    case 0x8:
      reg |= 1u << 4;
      break;  // communication
    case 0xF:
      reg |= 1u << 7;
      break;  // manufacturer specific
    default:
      break;
  }
  return reg;
}

std::uint32_t as_raw(std::int32_t v) {
  return static_cast<std::uint32_t>(v);
}
std::int32_t as_i32(std::uint32_t raw) {
  return static_cast<std::int32_t>(raw);
}
std::int16_t as_i16(std::uint32_t raw) {
  return static_cast<std::int16_t>(raw & 0xFFFFu);
}
std::int8_t as_i8(std::uint32_t raw) {
  return static_cast<std::int8_t>(raw & 0xFFu);
}

}  // namespace

double VirtualDriveMechanics::counts_per_m() const {
  return encoder_counts_per_motor_rev * gear_ratio / (2.0 * std::numbers::pi * spool_radius_m);
}

VirtualCia402Drive::VirtualCia402Drive(const VirtualDriveConfig& config)
    : config_(config),
      counts_per_m_(config.mechanics.counts_per_m()),
      sdo_(od_, config.sdo_timeout_ms) {
  if (config.node_id < co::kMinNodeId || config.node_id > co::kMaxNodeId) {
    throw std::invalid_argument("virtual CiA 402 drive: node id " + std::to_string(config.node_id) +
                                " is not in 1..127");
  }
  build_dictionary();
  sdo_.set_access_hook([this](std::uint16_t index, std::uint8_t) -> SdoResult {
    if (config_.sdo_abort_on != 0 && index == config_.sdo_abort_on &&
        nmt_ == co::NmtState::kPreOperational) {
      return static_cast<SdoAbort>(config_.sdo_abort_code);
    }
    return std::nullopt;
  });
  measured_counts_ = config_.initial_rest_length_m * counts_per_m_;
  command_counts_ = measured_counts_;
  power_on();
  update_feedback();
}

void VirtualCia402Drive::build_dictionary() {
  const std::uint8_t n = config_.node_id;
  auto ro = [this](std::uint16_t index, std::uint8_t sub, std::uint8_t size, bool is_signed,
                   OdPdo pdo, std::uint32_t value) {
    od_.add({.index = index,
             .sub = sub,
             .size_bytes = size,
             .is_signed = is_signed,
             .access = OdAccess::kReadOnly,
             .pdo = pdo,
             .value = value});
  };
  auto constant = [this](std::uint16_t index, std::uint8_t sub, std::uint8_t size,
                         std::uint32_t value) {
    od_.add({.index = index,
             .sub = sub,
             .size_bytes = size,
             .access = OdAccess::kConst,
             .value = value});
  };

  constant(co::kObjDeviceType, 0, 4, co::kDeviceTypeCia402Servo);
  ro(co::kObjErrorRegister, 0, 1, false, OdPdo::kTx, 0);
  od_.add({.index = 0x1008,
           .sub = 0,
           .size_bytes = 0,
           .access = OdAccess::kConst,
           .text = kDeviceName});
  constant(co::kObjConsumerHeartbeatTime, 0, 1, 1);
  // Sub 1: producer node << 16 | time in ms; monitoring starts at that node's first heartbeat.
  od_.add({.index = co::kObjConsumerHeartbeatTime,
           .sub = 1,
           .size_bytes = 4,
           .value = 0,
           .on_write = [this](std::uint32_t) {
             consumer_seen_ = false;
             consumer_event_ = false;
           }});
  od_.add({.index = co::kObjProducerHeartbeatTime,
           .sub = 0,
           .size_bytes = 2,
           .value = 0,
           .on_write = [this](std::uint32_t ms) {
             next_heartbeat_us_ = now_us_ + static_cast<std::uint64_t>(ms) * 1000u;
           }});
  constant(0x1018, 0, 1, 4);
  constant(0x1018, 1, 4, kVendorId);
  constant(0x1018, 2, 4, kProductCode);
  constant(0x1018, 3, 4, kRevision);
  constant(0x1018, 4, 4, n);

  // CiA 402's predefined mapping until the master configures its own: RPDO1 the controlword,
  // TPDO1 the statusword, both on their predefined COB-IDs, valid, every SYNC.
  const std::array<PdoMapped, 1> rpdo_default{{{c402::kObjControlword, 0, 16}}};
  const std::array<PdoMapped, 1> tpdo_default{{{c402::kObjStatusword, 0, 16}}};
  add_pdo_objects(od_, rpdo_, co::kCobRpdo1Base + n, rpdo_default);
  add_pdo_objects(od_, tpdo_, co::kCobTpdo1Base + n, tpdo_default);

  ro(c402::kObjErrorCode, 0, 2, false, OdPdo::kTx, 0);
  od_.add({.index = c402::kObjControlword,
           .sub = 0,
           .size_bytes = 2,
           .pdo = OdPdo::kRx,
           .value = 0,
           .on_write = [this](std::uint32_t cw) {
             // From an RPDO, the controlword acts once every object of the PDO is stored, so
             // that a new set-point sees the target that came with it.
             if (unpacking_rpdo_) {
               rpdo_controlword_ = static_cast<std::uint16_t>(cw);
               rpdo_has_controlword_ = true;
             } else {
               apply_controlword(static_cast<std::uint16_t>(cw));
             }
           }});
  ro(c402::kObjStatusword, 0, 2, false, OdPdo::kTx, 0);
  od_.add({.index = c402::kObjQuickStopOption,
           .sub = 0,
           .size_bytes = 2,
           .is_signed = true,
           .value = as_raw(c402::kQuickStopRampThenDisable),
           .check = [](std::uint32_t raw) -> SdoResult {
             const std::int16_t v = as_i16(raw);
             if (v != 2 && v != 6) return SdoAbort::kInvalidValue;
             return std::nullopt;
           },
           .on_write = [this](std::uint32_t raw) { sm_.set_quick_stop_stays(as_i16(raw) == 6); }});
  // CiA 402-2's default is 1 (fault signal); the board writes 3 (quick stop) at bring-up.
  od_.add({.index = c402::kObjAbortConnectionOption,
           .sub = 0,
           .size_bytes = 2,
           .is_signed = true,
           .value = as_raw(static_cast<std::int16_t>(c402::AbortConnectionOption::kFaultSignal)),
           .check = [](std::uint32_t raw) -> SdoResult {
             // 0..3 are the profile's; negative values are manufacturer-specific: none here.
             const std::int16_t v = as_i16(raw);
             if (v < 0 || v > 3) return SdoAbort::kInvalidValue;
             return std::nullopt;
           }});
  od_.add({.index = c402::kObjFaultReactionOption,
           .sub = 0,
           .size_bytes = 2,
           .is_signed = true,
           .value = as_raw(c402::kFaultReactionQuickStopRamp),
           .check = [](std::uint32_t raw) -> SdoResult {
             const std::int16_t v = as_i16(raw);
             if (v != 0 && v != 2) return SdoAbort::kInvalidValue;
             return std::nullopt;
           }});
  od_.add({.index = c402::kObjModesOfOperation,
           .sub = 0,
           .size_bytes = 1,
           .is_signed = true,
           .pdo = OdPdo::kRx,
           .value = 0,
           .check = [this](std::uint32_t raw) -> SdoResult {
             const std::int8_t v = as_i8(raw);
             if (v == 0 || v == static_cast<std::int8_t>(c402::Mode::kProfilePosition)) {
               return std::nullopt;
             }
             if (v == static_cast<std::int8_t>(c402::Mode::kCyclicSyncPosition) &&
                 config_.offers_csp) {
               return std::nullopt;
             }
             return SdoAbort::kInvalidValue;
           },
           .on_write =
               [this](std::uint32_t raw) {
                 od_.set(c402::kObjModesDisplay, 0, raw & 0xFFu);
                 // A mode change holds where the command is; it does not jump to an old target.
                 goal_counts_ = command_counts_;
                 pp_buffered_ = false;
                 setpoint_ack_ = false;
               }});
  ro(c402::kObjModesDisplay, 0, 1, true, OdPdo::kTx, 0);
  ro(c402::kObjPositionActual, 0, 4, true, OdPdo::kTx, 0);
  od_.add({.index = c402::kObjMaxCurrent, .sub = 0, .size_bytes = 2, .value = 1000});
  od_.add(
      {.index = c402::kObjMotorRatedCurrent,
       .sub = 0,
       .size_bytes = 4,
       .value = static_cast<std::uint32_t>(std::lround(config_.mechanics.rated_current_A * 1000.0)),
       .check = [](std::uint32_t mA) -> SdoResult {
         if (mA == 0) return SdoAbort::kValueTooLow;
         return std::nullopt;
       }});
  ro(c402::kObjTorqueActual, 0, 2, true, OdPdo::kTx, 0);
  ro(c402::kObjCurrentActual, 0, 2, true, OdPdo::kTx, 0);
  od_.add({.index = c402::kObjTargetPosition,
           .sub = 0,
           .size_bytes = 4,
           .is_signed = true,
           .pdo = OdPdo::kRx,
           .value = 0});
  constant(c402::kObjSoftwarePositionLimit, 0, 1, 2);
  // Defaults: the whole range, i.e. no limit until the master sets one.
  od_.add({.index = c402::kObjSoftwarePositionLimit,
           .sub = 1,
           .size_bytes = 4,
           .is_signed = true,
           .value = as_raw(std::numeric_limits<std::int32_t>::min()),
           .check = [this](std::uint32_t raw) -> SdoResult {
             if (as_i32(raw) > od_.get_signed(c402::kObjSoftwarePositionLimit, 2)) {
               return SdoAbort::kMaxLessThanMin;
             }
             return std::nullopt;
           }});
  od_.add({.index = c402::kObjSoftwarePositionLimit,
           .sub = 2,
           .size_bytes = 4,
           .is_signed = true,
           .value = as_raw(std::numeric_limits<std::int32_t>::max()),
           .check = [this](std::uint32_t raw) -> SdoResult {
             if (as_i32(raw) < od_.get_signed(c402::kObjSoftwarePositionLimit, 1)) {
               return SdoAbort::kMaxLessThanMin;
             }
             return std::nullopt;
           }});
  od_.add({.index = c402::kObjMaxMotorSpeed,
           .sub = 0,
           .size_bytes = 4,
           .value = config_.max_motor_speed_rpm,
           .check = [](std::uint32_t rpm) -> SdoResult {
             if (rpm == 0) return SdoAbort::kValueTooLow;
             return std::nullopt;
           }});
  const double max_counts_per_s =
      config_.max_motor_speed_rpm / 60.0 * config_.mechanics.encoder_counts_per_motor_rev;
  od_.add({.index = c402::kObjProfileVelocity,
           .sub = 0,
           .size_bytes = 4,
           .value = static_cast<std::uint32_t>(std::lround(max_counts_per_s))});
  constant(c402::kObjSupportedDriveModes, 0, 4,
           c402::kSupportsProfilePosition |
               (config_.offers_csp ? c402::kSupportsCyclicSyncPosition : 0u));
}

void VirtualCia402Drive::power_on() {
  const bool in_fault =
      config_.power_up_in_fault && (!powered_ || config_.power_up_fault_persistent);
  sm_.set_quick_stop_stays(false);
  sm_.set_fault_persistent(false);
  driving_ = false;
  rpdo_pending_ = false;
  setpoint_ack_ = false;
  pp_buffered_ = false;
  previous_cw_ = 0;
  sm_.power_up(in_fault);
  // The boot-up message, then the node is pre-operational.
  hal::CanFrame boot_up;
  boot_up.id = static_cast<std::uint16_t>(co::kCobHeartbeatBase + config_.node_id);
  boot_up.dlc = 1;
  boot_up.data[0] = static_cast<std::uint8_t>(co::NmtState::kBootUp);
  pending_.push_back(boot_up);
  nmt_ = co::NmtState::kPreOperational;
  fault_register_ = 0;
  consumer_register_ = 0;
  transient_register_ = 0;
  consumer_seen_ = false;
  consumer_event_ = false;
  set_error_register();
  if (in_fault) {
    sm_.set_fault_persistent(config_.power_up_fault_persistent);
    ++stats_.faults;
    od_.set(c402::kObjErrorCode, 0, config_.power_up_error_code);
    fault_register_ = error_register_for(config_.power_up_error_code);
    set_error_register();
    pending_.push_back(emcy_frame(config_.power_up_error_code));
  }
  ramp_done_ = true;
}

hal::CanFrame VirtualCia402Drive::emcy_frame(std::uint16_t code) const {
  hal::CanFrame f;
  f.id = static_cast<std::uint16_t>(co::kCobEmcyBase + config_.node_id);
  f.dlc = 8;
  f.data[0] = static_cast<std::uint8_t>(code & 0xFFu);
  f.data[1] = static_cast<std::uint8_t>(code >> 8);
  f.data[2] = static_cast<std::uint8_t>(od_.get(co::kObjErrorRegister, 0));
  return f;
}

void VirtualCia402Drive::flush(std::vector<hal::CanFrame>& out) {
  for (const hal::CanFrame& f : pending_) {
    const bool is_emcy = f.id == co::kCobEmcyBase + config_.node_id;
    // CiA 301: no EMCY in stopped.
    if (is_emcy && nmt_ == co::NmtState::kStopped) continue;
    if (is_emcy) ++stats_.emcy_sent;
    out.push_back(f);
  }
  pending_.clear();
}

void VirtualCia402Drive::set_error_register() {
  od_.set(co::kObjErrorRegister, 0, fault_register_ | consumer_register_ | transient_register_);
}

void VirtualCia402Drive::raise_transient_error(std::uint16_t code, std::uint64_t clear_at_us) {
  transient_clear_at_us_ =
      transient_register_ == 0 ? clear_at_us : std::max(transient_clear_at_us_, clear_at_us);
  transient_register_ |= error_register_for(code);
  set_error_register();
  pending_.push_back(emcy_frame(code));
}

void VirtualCia402Drive::clear_error(std::uint8_t& source) {
  if (source == 0) return;
  source = 0;
  set_error_register();
  // CiA 301: an error gone is an EMCY with code 0x0000 and the register of what remains.
  pending_.push_back(emcy_frame(kEmcyNoError));
}

void VirtualCia402Drive::send_emcy(std::uint16_t code, std::vector<hal::CanFrame>& out) {
  raise_transient_error(
      code, now_us_ + static_cast<std::uint64_t>(std::llround(config_.emcy_duration_s * 1e6)));
  flush(out);
}

void VirtualCia402Drive::set_heartbeat_lost(bool lost) {
  if (heartbeat_lost_ && !lost) {
    next_heartbeat_us_ =
        now_us_ + static_cast<std::uint64_t>(od_.get(co::kObjProducerHeartbeatTime, 0)) * 1000u;
  }
  heartbeat_lost_ = lost;
}

double VirtualCia402Drive::since_power_on_s() const {
  return static_cast<double>(now_us_ - power_on_us_) * 1e-6;
}

c402::Mode VirtualCia402Drive::mode() const {
  return static_cast<c402::Mode>(as_i8(od_.get(c402::kObjModesOfOperation, 0)));
}

double VirtualCia402Drive::speed_limit_counts_per_s() const {
  const double max_motor_counts_per_s =
      od_.get(c402::kObjMaxMotorSpeed, 0) / 60.0 * config_.mechanics.encoder_counts_per_motor_rev;
  return std::min(max_motor_counts_per_s,
                  static_cast<double>(od_.get(c402::kObjProfileVelocity, 0)));
}

std::int32_t VirtualCia402Drive::clamp_to_limits(std::int32_t target, bool& clamped) const {
  const std::int32_t lo = od_.get_signed(c402::kObjSoftwarePositionLimit, 1);
  const std::int32_t hi = od_.get_signed(c402::kObjSoftwarePositionLimit, 2);
  const std::int32_t t = std::clamp(target, lo, hi);
  clamped = t != target;
  return t;
}

void VirtualCia402Drive::apply_controlword(std::uint16_t cw) {
  const State before = sm_.state();
  sm_.on_controlword(cw);
  const State after = sm_.state();
  after_transition(before);
  if (before == State::kFault && after == State::kSwitchOnDisabled) {
    // Transition 15: the fault is gone.
    od_.set(c402::kObjErrorCode, 0, 0);
    clear_error(fault_register_);
  }
  const bool new_setpoint_edge =
      (cw & c402::kCwNewSetPoint) != 0 && (previous_cw_ & c402::kCwNewSetPoint) == 0;
  if ((cw & c402::kCwNewSetPoint) == 0) setpoint_ack_ = false;
  previous_cw_ = cw;
  if (new_setpoint_edge && after == State::kOperationEnabled &&
      mode() == c402::Mode::kProfilePosition) {
    bool clamped = false;
    const double target = clamp_to_limits(od_.get_signed(c402::kObjTargetPosition, 0), clamped);
    const bool moving = std::abs(goal_counts_ - command_counts_) >= 0.5;
    if ((cw & c402::kCwChangeSetImmediately) != 0 || !moving) {
      goal_counts_ = target;
      internal_limit_ = clamped;
      pp_buffered_ = false;
      setpoint_ack_ = true;
    } else if (!pp_buffered_) {
      pp_buffered_goal_ = target;
      pp_buffered_clamped_ = clamped;
      pp_buffered_ = true;
      setpoint_ack_ = true;
    }  // else the one buffer is full: not acknowledged, the master retries
  }
  update_feedback();
}

void VirtualCia402Drive::after_transition(State before) {
  const State after = sm_.state();
  if (after == before) return;
  switch (after) {
    case State::kOperationEnabled:
      // From the position the motor is at; a target only moves it from the next set-point / SYNC.
      driving_ = true;
      command_counts_ = measured_counts_;
      velocity_counts_per_s_ = 0.0;
      goal_counts_ = command_counts_;
      internal_limit_ = false;
      pp_buffered_ = false;
      setpoint_ack_ = false;
      break;
    case State::kQuickStopActive:
      ramp_done_ = !driving_;
      break;
    case State::kFaultReactionActive:
      ramp_done_ = !driving_ || as_i16(od_.get(c402::kObjFaultReactionOption, 0)) == 0;
      if (ramp_done_) driving_ = false;
      break;
    default:
      driving_ = false;
      break;
  }
}

void VirtualCia402Drive::start_fault(std::uint16_t code) {
  const State before = sm_.state();
  if (!sm_.fault()) return;
  ++stats_.faults;
  od_.set(c402::kObjErrorCode, 0, code);
  fault_register_ = error_register_for(code);
  set_error_register();
  pending_.push_back(emcy_frame(code));
  after_transition(before);
  update_feedback();
}

void VirtualCia402Drive::on_heartbeat_event() {
  // CiA 301: the heartbeat event, reported once per loss, an error present until the heartbeat
  // returns. CiA 402: the connection is lost, the drive reacts as 0x6007 says while its power
  // stage is on (ready to switch on, switched on, operation enabled).
  consumer_event_ = true;
  consumer_register_ = error_register_for(kEmcyHeartbeatLost);
  set_error_register();
  const State s = sm_.state();
  const bool powered =
      s == State::kReadyToSwitchOn || s == State::kSwitchedOn || s == State::kOperationEnabled;
  const auto option =
      static_cast<c402::AbortConnectionOption>(as_i16(od_.get(c402::kObjAbortConnectionOption, 0)));
  if (powered && option == c402::AbortConnectionOption::kFaultSignal) {
    start_fault(kEmcyHeartbeatLost);  // its EMCY is the event's
    return;
  }
  pending_.push_back(emcy_frame(kEmcyHeartbeatLost));
  if (!powered) return;
  // The drive's own command, as table 33 would take it from a controlword: quick stop goes
  // through quick stop active (11) from operation enabled, straight to switch on disabled (7, 10)
  // from the others; disable voltage goes to switch on disabled (7, 9, 10).
  if (option == c402::AbortConnectionOption::kQuickStop) {
    apply_internal_command(c402::kCmdQuickStop);
  } else if (option == c402::AbortConnectionOption::kDisableVoltage) {
    apply_internal_command(c402::kCmdDisableVoltage);
  }
}

void VirtualCia402Drive::apply_internal_command(std::uint16_t cw) {
  const State before = sm_.state();
  sm_.on_controlword(cw);
  after_transition(before);
  update_feedback();
}

void VirtualCia402Drive::inject_fault(std::uint16_t error_code) {
  start_fault(error_code);
}

void VirtualCia402Drive::update_motion(std::uint64_t now_us) {
  const double dt_s = motion_clock_started_ && now_us > last_motion_us_
                          ? static_cast<double>(now_us - last_motion_us_) * 1e-6
                          : 0.0;
  if (!motion_clock_started_ || now_us > last_motion_us_) last_motion_us_ = now_us;
  motion_clock_started_ = true;

  const State s = sm_.state();
  if (s == State::kOperationEnabled && driving_) {
    const c402::Mode m = mode();
    if (m == c402::Mode::kProfilePosition || m == c402::Mode::kCyclicSyncPosition) {
      const double max_step = speed_limit_counts_per_s() * dt_s;
      const double step = std::clamp(goal_counts_ - command_counts_, -max_step, max_step);
      command_counts_ += step;
      if (dt_s > 0.0) velocity_counts_per_s_ = step / dt_s;  // a SYNC at the same instant keeps it
      if (m == c402::Mode::kProfilePosition && pp_buffered_ &&
          std::abs(goal_counts_ - command_counts_) < 0.5) {
        goal_counts_ = pp_buffered_goal_;
        internal_limit_ = pp_buffered_clamped_;
        pp_buffered_ = false;
      }
    } else {
      velocity_counts_per_s_ = 0.0;  // no mode: stands where it was enabled
    }
  } else if ((s == State::kQuickStopActive || s == State::kFaultReactionActive) && !ramp_done_) {
    const double decel = config_.quick_stop_deceleration_mps2 * counts_per_m_;
    const double speed = std::max(0.0, std::abs(velocity_counts_per_s_) - decel * dt_s);
    const double dir = velocity_counts_per_s_ < 0.0 ? -1.0 : 1.0;
    command_counts_ += dir * speed * dt_s;
    velocity_counts_per_s_ = dir * speed;
    if (speed <= 0.0) {
      ramp_done_ = true;
      driving_ = false;
    }
  }
  if (sm_.state() == State::kQuickStopActive && ramp_done_) {
    driving_ = false;
    sm_.quick_stop_done();
  }
  if (sm_.state() == State::kFaultReactionActive && ramp_done_) {
    driving_ = false;
    sm_.fault_reaction_done();
  }
  if (!driving_) {
    command_counts_ = measured_counts_;
    velocity_counts_per_s_ = 0.0;
  }
}

std::uint16_t VirtualCia402Drive::statusword() const {
  const State s = sm_.state();
  std::uint16_t sw = static_cast<std::uint16_t>(c402::statusword_bits(s) | c402::kSwRemote);
  if (s == State::kReadyToSwitchOn || s == State::kSwitchedOn || s == State::kOperationEnabled ||
      s == State::kQuickStopActive) {
    sw |= c402::kSwVoltageEnabled;
  }
  if (s == State::kOperationEnabled) {
    const c402::Mode m = mode();
    const bool at_goal = std::abs(goal_counts_ - command_counts_) < 0.5;
    if (m == c402::Mode::kProfilePosition) {
      if (at_goal && !pp_buffered_) sw |= c402::kSwTargetReached;
      if (setpoint_ack_) sw |= c402::kSwSetPointAcknowledge;
    } else if (m == c402::Mode::kCyclicSyncPosition) {
      if (at_goal) sw |= c402::kSwTargetReached;
      sw |= c402::kSwSetPointAcknowledge;  // CSP: the drive follows the target
    }
    if (internal_limit_) sw |= c402::kSwInternalLimit;
    const double window_counts = config_.following_error_window_m * counts_per_m_;
    if (stalled_ || std::abs(command_counts_ - measured_counts_) > window_counts) {
      sw |= c402::kSwFollowingError;
    }
  }
  if (s == State::kQuickStopActive && ramp_done_) sw |= c402::kSwTargetReached;
  return sw;
}

void VirtualCia402Drive::update_feedback() {
  od_.set(c402::kObjPositionActual, 0,
          as_raw(static_cast<std::int32_t>(
              std::lround(std::clamp(measured_counts_, -2.147e9, 2.147e9)))));
  const VirtualDriveMechanics& m = config_.mechanics;
  const double current_A = tension_N_ * m.spool_radius_m / m.gear_ratio / m.torque_constant_NmPerA;
  const double rated_A = od_.get(c402::kObjMotorRatedCurrent, 0) / 1000.0;
  const double per_mille = std::clamp(current_A / rated_A * 1000.0, -32768.0, 32767.0);
  const auto raw = static_cast<std::uint32_t>(
      static_cast<std::uint16_t>(static_cast<std::int16_t>(std::lround(per_mille))));
  od_.set(c402::kObjCurrentActual, 0, raw);
  od_.set(c402::kObjTorqueActual, 0, raw);  // rated torque = kt * rated current
  od_.set(c402::kObjStatusword, 0, statusword());
}

void VirtualCia402Drive::set_measured(double rest_length_m, double tension_N, bool stalled) {
  measured_counts_ = rest_length_m * counts_per_m_;
  tension_N_ = tension_N;
  stalled_ = stalled;
  if (!driving_) command_counts_ = measured_counts_;
  update_feedback();
}

bool VirtualCia402Drive::motor_powered() const {
  const State s = sm_.state();
  return s == State::kOperationEnabled || s == State::kQuickStopActive ||
         (s == State::kFaultReactionActive && driving_);
}

double VirtualCia402Drive::commanded_rest_length_m() const {
  return (driving_ ? command_counts_ : measured_counts_) / counts_per_m_;
}

void VirtualCia402Drive::run_schedule(std::vector<hal::CanFrame>& out) {
  const double t = since_power_on_s();
  if (!fault_fired_ && config_.fault_at_s >= 0.0 && t >= config_.fault_at_s) {
    fault_fired_ = true;
    start_fault(config_.fault_code);
  }
  if (!heartbeat_loss_fired_ && config_.heartbeat_lost_at_s >= 0.0 &&
      t >= config_.heartbeat_lost_at_s) {
    heartbeat_loss_fired_ = true;
    set_heartbeat_lost(true);
  }
  if (!emcy_fired_ && config_.emcy_at_s >= 0.0 && t >= config_.emcy_at_s) {
    emcy_fired_ = true;
    send_emcy(config_.emcy_code, out);
  }
}

void VirtualCia402Drive::tick(std::uint64_t now_us, std::vector<hal::CanFrame>& out) {
  if (!powered_) {
    powered_ = true;
    power_on_us_ = now_us;
  }
  now_us_ = now_us;
  flush(out);
  if (transient_register_ != 0 && now_us >= transient_clear_at_us_) {
    clear_error(transient_register_);
  }
  run_schedule(out);
  if (const std::optional<SdoPayload> abort = sdo_.on_tick(now_us)) {
    hal::CanFrame f;
    f.id = static_cast<std::uint16_t>(co::kCobSdoTxBase + config_.node_id);
    f.dlc = 8;
    std::copy(abort->begin(), abort->end(), f.data.begin());
    out.push_back(f);
    ++stats_.sdo_aborts_sent;
  }
  const std::uint32_t consumer_ms = od_.get(co::kObjConsumerHeartbeatTime, 1) & 0xFFFFu;
  if (consumer_ms != 0 && consumer_seen_ && !consumer_event_ &&
      now_us - consumer_last_us_ > static_cast<std::uint64_t>(consumer_ms) * 1000u) {
    on_heartbeat_event();
  }
  update_motion(now_us);
  update_feedback();
  const std::uint32_t period_ms = od_.get(co::kObjProducerHeartbeatTime, 0);
  if (period_ms > 0 && !heartbeat_lost_ && now_us >= next_heartbeat_us_) {
    hal::CanFrame hb;
    hb.id = static_cast<std::uint16_t>(co::kCobHeartbeatBase + config_.node_id);
    hb.dlc = 1;
    hb.data[0] = static_cast<std::uint8_t>(nmt_);
    out.push_back(hb);
    ++stats_.heartbeats_sent;
    const std::uint64_t period_us = static_cast<std::uint64_t>(period_ms) * 1000u;
    next_heartbeat_us_ += period_us;
    if (next_heartbeat_us_ <= now_us) next_heartbeat_us_ = now_us + period_us;
  }
  flush(out);
}

void VirtualCia402Drive::on_frame(const hal::CanFrame& frame, std::uint64_t now_us,
                                  std::vector<hal::CanFrame>& out) {
  if (!powered_) {
    powered_ = true;
    power_on_us_ = now_us;
  }
  now_us_ = now_us;
  flush(out);
  const std::uint16_t n = config_.node_id;
  if (frame.id == co::kCobNmt) {
    handle_nmt(frame, out);
  } else if (frame.id == co::kCobSync) {
    handle_sync(out);
  } else if (frame.id == co::kCobSdoRxBase + n) {
    handle_sdo(frame, out);
  } else if (nmt_ == co::NmtState::kOperational && pdo_valid(od_, rpdo_) &&
             frame.id == pdo_cob_id(od_, rpdo_)) {
    ++stats_.rpdos_received;
    rpdo_frame_ = frame;
    rpdo_pending_ = true;
  } else if ((frame.id & co::kFunctionMask) == co::kCobHeartbeatBase && frame.dlc >= 1) {
    const std::uint32_t consumer = od_.get(co::kObjConsumerHeartbeatTime, 1);
    const auto producer = static_cast<std::uint16_t>((consumer >> 16) & co::kNodeIdMask);
    if ((consumer & 0xFFFFu) != 0 && producer != 0 && (frame.id & co::kNodeIdMask) == producer) {
      consumer_seen_ = true;
      consumer_event_ = false;
      consumer_last_us_ = now_us;
      clear_error(consumer_register_);
    }
  }
  flush(out);
}

void VirtualCia402Drive::handle_nmt(const hal::CanFrame& frame, std::vector<hal::CanFrame>& out) {
  if (frame.dlc < 2) return;
  if (frame.data[1] != 0 && frame.data[1] != config_.node_id) return;
  switch (static_cast<co::NmtCommand>(frame.data[0])) {
    case co::NmtCommand::kStart:
      nmt_ = co::NmtState::kOperational;
      break;
    case co::NmtCommand::kStop:
      nmt_ = co::NmtState::kStopped;
      sdo_.reset();
      break;
    case co::NmtCommand::kEnterPreOperational:
      nmt_ = co::NmtState::kPreOperational;
      break;
    case co::NmtCommand::kResetNode:
      od_.reset_to_defaults(0x0000, 0xFFFF);
      sdo_.reset();
      power_on();
      update_feedback();
      break;
    case co::NmtCommand::kResetCommunication: {
      od_.reset_to_defaults(co::kObjDeviceType, 0x1FFF);
      sdo_.reset();
      rpdo_pending_ = false;
      // 0x1016 is off again; the register keeps the errors still present.
      consumer_seen_ = false;
      consumer_event_ = false;
      consumer_register_ = 0;
      set_error_register();
      hal::CanFrame boot_up;
      boot_up.id = static_cast<std::uint16_t>(co::kCobHeartbeatBase + config_.node_id);
      boot_up.dlc = 1;
      boot_up.data[0] = static_cast<std::uint8_t>(co::NmtState::kBootUp);
      pending_.push_back(boot_up);
      nmt_ = co::NmtState::kPreOperational;
      break;
    }
    default:
      break;  // not an NMT command: ignored
  }
  flush(out);
}

void VirtualCia402Drive::handle_sync(std::vector<hal::CanFrame>& out) {
  if (nmt_ != co::NmtState::kOperational) return;
  if (rpdo_pending_) {
    rpdo_pending_ = false;
    const std::span<const std::uint8_t> data(rpdo_frame_.data.data(), rpdo_frame_.dlc);
    unpacking_rpdo_ = true;
    rpdo_has_controlword_ = false;
    const bool complete = unpack_rpdo(od_, rpdo_, data);
    unpacking_rpdo_ = false;
    if (!complete) raise_transient_error(kEmcyPdoLength, now_us_);
    if (rpdo_has_controlword_) apply_controlword(rpdo_controlword_);
  }
  if (sm_.state() == State::kOperationEnabled && mode() == c402::Mode::kCyclicSyncPosition) {
    bool clamped = false;
    goal_counts_ = clamp_to_limits(od_.get_signed(c402::kObjTargetPosition, 0), clamped);
    internal_limit_ = clamped;
  }
  update_motion(now_us_);
  update_feedback();
  if (pdo_valid(od_, tpdo_)) {
    out.push_back(pack_tpdo(od_, tpdo_));
    ++stats_.tpdos_sent;
  }
}

void VirtualCia402Drive::handle_sdo(const hal::CanFrame& frame, std::vector<hal::CanFrame>& out) {
  if (nmt_ == co::NmtState::kStopped || frame.dlc != 8) return;
  ++stats_.sdo_requests;
  SdoPayload req{};
  std::copy(frame.data.begin(), frame.data.begin() + 8, req.begin());
  const std::optional<SdoPayload> resp = sdo_.on_request(req, now_us_);
  update_feedback();
  if (!resp) return;
  hal::CanFrame f;
  f.id = static_cast<std::uint16_t>(co::kCobSdoTxBase + config_.node_id);
  f.dlc = 8;
  std::copy(resp->begin(), resp->end(), f.data.begin());
  if ((*resp)[0] == static_cast<std::uint8_t>(static_cast<std::uint8_t>(co::SdoServerCs::kAbort)
                                              << co::kSdoCsShift)) {
    ++stats_.sdo_aborts_sent;
  }
  out.push_back(f);
}

}  // namespace sb::sim
