#include "firmware/drives/cia402/cia402_drive_bank.hpp"

#include <cstdio>

namespace sb::fw::cia402 {
namespace {

// The TPDO and RPDO layouts below are the mapping the bring-up writes (drive_bus_map.hpp).
static_assert(kRpdo1Map[0].index == kObjControlword && kRpdo1Map[1].index == kObjTargetPosition);
static_assert(kTpdo1Map[0].index == kObjStatusword && kTpdo1Map[1].index == kObjPositionActual &&
              kTpdo1Map[2].index == kObjCurrentActual);
constexpr std::uint8_t kRpdo1Bytes = pdo_bits(kRpdo1Map) / 8;
constexpr std::uint8_t kTpdo1Bytes = pdo_bits(kTpdo1Map) / 8;
// An EMCY: error code (u16), error register (u8), manufacturer bytes.
constexpr std::uint8_t kEmcyMinBytes = 3;

std::uint16_t le16(const std::uint8_t* b) {
  return static_cast<std::uint16_t>(b[0] | b[1] << 8);
}
std::uint32_t le32(const std::uint8_t* b) {
  return static_cast<std::uint32_t>(b[0]) | static_cast<std::uint32_t>(b[1]) << 8 |
         static_cast<std::uint32_t>(b[2]) << 16 | static_cast<std::uint32_t>(b[3]) << 24;
}

// How long since `since`; 0 when since lies ahead (a stamp from a clock read after now_us).
std::uint64_t elapsed(std::uint64_t now_us, std::uint64_t since_us) {
  return now_us > since_us ? now_us - since_us : 0;
}

const char* failure_text(BankFailure f) {
  switch (f) {
    case BankFailure::kNone:
      return "none";
    case BankFailure::kSdoAbort:
      return "SDO abort";
    case BankFailure::kSdoTimeout:
      return "SDO timeout";
    case BankFailure::kNotCia402:
      return "not a CiA 402 drive";
    case BankFailure::kNoPositionMode:
      return "offers neither cyclic synchronous nor profile position mode";
    case BankFailure::kRatedCurrentMismatch:
      return "motor rated current differs from the config's";
  }
  return "?";
}

}  // namespace

Cia402DriveBank::Cia402DriveBank(const hal::Clock& clock, const DriveConfig& config,
                                 const RestLengthLimits& limits, std::uint32_t feedback_timeout_us)
    : clock_(clock),
      config_(config),
      limits_(limits),
      units_(drive_units(config)),
      feedback_timeout_us_(feedback_timeout_us),
      heartbeat_timeout_us_(config.heartbeat_consumer_timeout_ms * 1000u),
      speed_counts_per_s_(
          speed_to_counts_per_s(static_cast<double>(config.speed_limit_mps), units_)),
      master_heartbeat_us_(static_cast<std::uint64_t>(config.master_heartbeat_ms) * 1000u) {
  for (int k = 0; k < kDrivesPerBus; ++k) {
    drives_[k].bank = this;
    drives_[k].k = k;
    Node& n = nodes_[k];
    n.id = drive_node_id(k);
    n.sdo.configure(n.id, config_.sdo_timeout_us, config_.sdo_retries);
    n.plan = make_bringup_plan(n.id, config_, limits_);
    n.retry_wait_us = config_.bringup_retry_us;
  }
}

std::array<hal::MuscleDrive*, kDrivesPerBus> Cia402DriveBank::drive_pointers() {
  std::array<hal::MuscleDrive*, kDrivesPerBus> out{};
  for (int k = 0; k < kDrivesPerBus; ++k) out[k] = &drives_[k];
  return out;
}

void Cia402DriveBank::Drive::command_rest_length(float target_m_in) {
  target_m = target_m_in;
  has_target = true;
}

hal::MuscleFeedback Cia402DriveBank::Drive::feedback() const {
  const Node& n = bank->nodes_[k];
  hal::MuscleFeedback fb;
  fb.rest_length_m = static_cast<float>(counts_to_rest_length_m(n.position_counts, bank->units_));
  fb.tension_N =
      static_cast<float>(current_permille_to_tension_N(n.current_permille, bank->units_));
  // A drive reports neither the cable's geometric length nor a stall.
  fb.stamp_us = n.tpdo_us;
  fb.valid = bank->feedback_valid(k, bank->clock_.now_us());
  return fb;
}

bool Cia402DriveBank::feedback_valid(int k, std::uint64_t now_us) const {
  const Node& n = nodes_[k];
  const Cia402DriveStatus& s = status_.drives[k];
  if (s.phase != BringupPhase::kRunning || !n.have_tpdo) return false;
  if (decode_statusword(n.statusword) != State::kOperationEnabled || s.emcy_active) return false;
  if (elapsed(now_us, n.tpdo_us) > feedback_timeout_us_) return false;
  return !n.heartbeat_watched || elapsed(now_us, n.heartbeat_us) <= heartbeat_timeout_us_;
}

// ---- frames from the bus ------------------------------------------------------------------

void Cia402DriveBank::on_frame(const hal::CanFrame& f) {
  const int node = f.id & canopen::kNodeIdMask;
  if (node < 1 || node > kDrivesPerBus) return;
  const int k = node - 1;
  switch (f.id & canopen::kFunctionMask) {
    case canopen::kCobEmcyBase:
      on_emcy(k, f);
      break;
    case canopen::kCobTpdo1Base:
      on_tpdo(k, f);
      break;
    case canopen::kCobSdoTxBase:
      nodes_[k].sdo.on_frame(f);
      break;
    case canopen::kCobHeartbeatBase:
      on_heartbeat(k, f);
      break;
    default:
      break;
  }
}

void Cia402DriveBank::on_emcy(int k, const hal::CanFrame& f) {
  if (f.dlc < kEmcyMinBytes) return;
  Cia402DriveStatus& s = status_.drives[k];
  const std::uint16_t code = le16(&f.data[0]);
  ++s.emcy_count;
  ++status_.emcy_frames;
  s.last_emcy_code = code;
  s.last_emcy_error_register = f.data[2];
  // CiA 301: every EMCY carries the error register (0x1001), whose bit 0 is set while any error is
  // present; an EMCY with register 0 (the error reset 0x0000, or a mere warning) says none is.
  s.emcy_active = f.data[2] != 0;
}

void Cia402DriveBank::on_tpdo(int k, const hal::CanFrame& f) {
  // Before the bring-up has mapped it, a 0x180 + n frame may carry another layout.
  if (status_.drives[k].phase != BringupPhase::kRunning || f.dlc < kTpdo1Bytes) return;
  Node& n = nodes_[k];
  n.statusword = le16(&f.data[0]);
  n.position_counts = static_cast<std::int32_t>(le32(&f.data[2]));
  n.current_permille = static_cast<std::int16_t>(le16(&f.data[6]));
  n.tpdo_us = clock_.now_us();
  n.have_tpdo = true;
  ++status_.tpdo_received;
}

void Cia402DriveBank::on_heartbeat(int k, const hal::CanFrame& f) {
  if (f.dlc < 1) return;
  Node& n = nodes_[k];
  Cia402DriveStatus& s = status_.drives[k];
  const auto state = static_cast<canopen::NmtState>(f.data[0] & 0x7F);
  s.nmt = state;
  s.nmt_heard = true;
  n.heartbeat_us = clock_.now_us();
  // A boot-up message: the drive restarted and forgot its configuration (also one whose last
  // bring-up failed: it may be a repaired drive).
  if (state == canopen::NmtState::kBootUp) n.restart_due = true;
}

// ---- the cycle ------------------------------------------------------------------------------

bool Cia402DriveBank::send(const hal::CanFrame& f, hal::CanPort& port) {
  // Never wait: a late frame is worth less than an on-time next cycle.
  if (port.send(f, 0) == hal::CanStatus::kOk) return true;
  ++own_send_failures_;
  return false;
}

void Cia402DriveBank::send_heartbeat(std::uint64_t now_us, hal::CanPort& port) {
  if (now_us < next_heartbeat_us_) return;
  hal::CanFrame hb;
  hb.id = static_cast<std::uint16_t>(canopen::kCobHeartbeatBase + kMasterNodeId);
  hb.dlc = 1;
  hb.data[0] = static_cast<std::uint8_t>(canopen::NmtState::kOperational);
  // A refused frame is tried again next cycle; a late cycle does not bunch heartbeats up.
  if (!send(hb, port)) return;
  ++status_.heartbeats_sent;
  next_heartbeat_us_ = next_heartbeat_us_ == 0 ? now_us + master_heartbeat_us_
                                               : next_heartbeat_us_ + master_heartbeat_us_;
  if (next_heartbeat_us_ <= now_us) next_heartbeat_us_ = now_us + master_heartbeat_us_;
}

void Cia402DriveBank::start_bringup(int k, std::uint64_t now_us) {
  Node& n = nodes_[k];
  Cia402DriveStatus& s = status_.drives[k];
  n.sdo.clear();
  n.plan = make_bringup_plan(n.id, config_, limits_);
  n.step = 0;
  n.have_tpdo = false;
  n.heartbeat_watched = false;
  n.was_enabled = false;
  n.setpoint_high = false;
  n.in_fault = false;
  n.error_code_due = false;
  n.reading_error_code = false;
  n.running_since_us = now_us;
  n.quick_stop_sdo = false;
  s.phase = BringupPhase::kConfiguring;
  s.bringup_step = 0;
  s.state = State::kUnknown;
  // Judged again once running; until then the bring-up's own timeouts watch the drive.
  s.heartbeat_lost = false;
  s.pdo_missing = false;
  ++s.bringup_attempts;
}

void Cia402DriveBank::fail(int k, std::uint64_t now_us, BankFailure why, std::uint32_t abort_code,
                           std::uint32_t value) {
  Node& n = nodes_[k];
  Cia402DriveStatus& s = status_.drives[k];
  n.failed_step = n.step;
  n.failed_abort_code = abort_code;
  n.failed_value = value;
  s.bringup_failed = true;
  s.bringup_failure = why;
  // Whatever the drive said, it may say otherwise later (powered, repaired, rebooted): try again,
  // each wait twice the last up to the ceiling.
  n.sdo.clear();
  s.phase = BringupPhase::kRetryWait;
  s.retry_wait_us = n.retry_wait_us;
  n.retry_at_us = now_us + n.retry_wait_us;
  const std::uint64_t doubled = static_cast<std::uint64_t>(n.retry_wait_us) * 2u;
  n.retry_wait_us = static_cast<std::uint32_t>(
      doubled < config_.bringup_retry_max_us ? doubled : config_.bringup_retry_max_us);
  n.quick_stop_sent = false;
}

void Cia402DriveBank::report_failure() {
  status_.failed = false;
  for (int k = 0; k < kDrivesPerBus; ++k) {
    const Cia402DriveStatus& s = status_.drives[k];
    if (!s.bringup_failed) continue;
    const Node& n = nodes_[k];
    const BringupStep st = bringup_step(n.failed_step, n.plan);
    status_.failed = true;
    status_.failure = s.bringup_failure;
    status_.failed_node = n.id;
    status_.failed_index = st.index;
    status_.failed_sub = st.sub;
    status_.failed_abort_code = n.failed_abort_code;
    status_.failed_value = n.failed_value;
    return;
  }
  status_.failure = BankFailure::kNone;
}

void Cia402DriveBank::quick_stop_by_sdo(int k, bool quick_stop) {
  Node& n = nodes_[k];
  if (n.quick_stop_sdo) {
    const SdoStatus st = n.sdo.status();
    if (st == SdoStatus::kBusy) return;
    // Answered, refused or unanswered: sent once in this wait either way (the next wait sends
    // it again while the stop holds).
    if (st == SdoStatus::kDone) ++status_.quick_stops_by_sdo;
    n.sdo.clear();
    n.quick_stop_sdo = false;
    n.quick_stop_sent = true;
    return;
  }
  if (!quick_stop || n.quick_stop_sent || status_.drives[k].phase != BringupPhase::kRetryWait) {
    return;
  }
  // No PDO reaches a drive that is not operational, but SDO does in pre-operational too: the
  // controlword written directly. A drive left enabled by a previous run (or a board restart)
  // stops on its quick-stop ramp; one that is not enabled takes no harm from it.
  n.quick_stop_sdo = n.sdo.download(kObjControlword, 0, kCmdQuickStop, 2);
}

void Cia402DriveBank::advance_bringup(int k, std::uint64_t now_us, hal::CanPort& port) {
  Node& n = nodes_[k];
  Cia402DriveStatus& s = status_.drives[k];
  // At most: take an answer, send an NMT command, start the next SDO: a bounded step.
  for (int i = 0; i < 3; ++i) {
    const BringupStep st = bringup_step(n.step, n.plan);
    if (st.action == BringupAction::kDone) return;
    if (st.action == BringupAction::kNmt) {
      hal::CanFrame f;
      f.id = canopen::kCobNmt;
      f.dlc = 2;
      f.data[0] = static_cast<std::uint8_t>(st.nmt);
      f.data[1] = n.id;
      if (!send(f, port)) return;
      s.bringup_step = ++n.step;
      if (st.nmt == canopen::NmtCommand::kStart) {
        s.phase = BringupPhase::kRunning;
        n.running_since_us = now_us;
        s.bringup_failed = false;
        s.bringup_failure = BankFailure::kNone;
        s.retry_wait_us = 0;
        n.retry_wait_us = config_.bringup_retry_us;
        return;
      }
      continue;
    }
    switch (n.sdo.status()) {
      case SdoStatus::kIdle:
        if (st.action == BringupAction::kUpload) {
          n.sdo.upload(st.index, st.sub);
        } else {
          n.sdo.download(st.index, st.sub, st.value, st.size);
        }
        return;
      case SdoStatus::kBusy:
        return;
      case SdoStatus::kDone:
        if (st.action == BringupAction::kUpload) {
          const std::uint32_t value = n.sdo.value();
          switch (judge_upload(st.check, value, config_, n.plan)) {
            case BringupVerdict::kOk:
              break;
            case BringupVerdict::kNotCia402:
              fail(k, now_us, BankFailure::kNotCia402, 0, value);
              return;
            case BringupVerdict::kNoPositionMode:
              fail(k, now_us, BankFailure::kNoPositionMode, 0, value);
              return;
            case BringupVerdict::kRatedCurrentMismatch:
              fail(k, now_us, BankFailure::kRatedCurrentMismatch, 0, value);
              return;
          }
          s.mode = n.plan.mode;
        }
        if (st.index == canopen::kObjProducerHeartbeatTime) {
          n.heartbeat_watched = true;
          n.heartbeat_us = now_us;
        }
        n.sdo.clear();
        s.bringup_step = ++n.step;
        continue;
      case SdoStatus::kAborted:
        fail(k, now_us, BankFailure::kSdoAbort, n.sdo.abort_code(), 0);
        return;
      case SdoStatus::kTimedOut:
        fail(k, now_us, BankFailure::kSdoTimeout, n.sdo.abort_code(), 0);
        return;
    }
  }
}

void Cia402DriveBank::supervise(int k, std::uint64_t now_us) {
  Node& n = nodes_[k];
  Cia402DriveStatus& s = status_.drives[k];
  s.pdo_missing =
      elapsed(now_us, n.have_tpdo ? n.tpdo_us : n.running_since_us) > feedback_timeout_us_;
  s.heartbeat_lost = n.heartbeat_watched && elapsed(now_us, n.heartbeat_us) > heartbeat_timeout_us_;
  const State state = n.have_tpdo ? decode_statusword(n.statusword) : State::kUnknown;
  s.state = state;
  s.statusword = n.statusword;

  if (state == State::kFault && !n.in_fault) {
    n.in_fault = true;
    n.error_code_due = true;
    n.reset_tried = false;
    ++s.faults;
  } else if (state != State::kFault && n.in_fault) {
    n.in_fault = false;
    // Our reset cleared it: whatever error the drive signalled by EMCY is gone with it.
    if (n.reset_tried) s.emcy_active = false;
  }
  if (n.error_code_due && n.sdo.status() != SdoStatus::kBusy) {
    n.sdo.clear();
    n.sdo.upload(kObjErrorCode, 0);
    n.error_code_due = false;
    n.reading_error_code = true;
  }
  if (n.reading_error_code && n.sdo.status() != SdoStatus::kBusy) {
    // An abort or a timeout leaves the code unknown (0); the fault reset goes ahead anyway.
    s.error_code =
        n.sdo.status() == SdoStatus::kDone ? static_cast<std::uint16_t>(n.sdo.value()) : 0;
    n.sdo.clear();
    n.reading_error_code = false;
  }

  if (state == State::kOperationEnabled) {
    if (!n.was_enabled) {
      // Enabled now, at the position the enable command carried: hold it until the node commands
      // again, so a command from before the enable cannot make the muscle jump.
      n.was_enabled = true;
      n.enabled_since_us = now_us;
      n.setpoint_counts = n.hold_counts;
      n.setpoint_high = false;
      drives_[k].has_target = false;
    } else if (s.fault_resets > 0 &&
               elapsed(now_us, n.enabled_since_us) >= config_.fault_count_reset_us) {
      s.fault_resets = 0;
    }
  } else {
    n.was_enabled = false;
    n.setpoint_high = false;
    if (n.have_tpdo) n.hold_counts = n.position_counts;
  }
  s.fault_resets_exhausted =
      n.in_fault && s.fault_resets >= config_.fault_reset_attempts &&
      (!n.reset_tried || elapsed(now_us, n.last_reset_us) >= config_.fault_reset_wait_us);
}

std::uint16_t Cia402DriveBank::fault_controlword(int k, std::uint64_t now_us) {
  Node& n = nodes_[k];
  Cia402DriveStatus& s = status_.drives[k];
  // The error code is read before a reset clears it.
  if (n.error_code_due || n.reading_error_code) return kCmdDisableVoltage;
  if (s.fault_resets >= config_.fault_reset_attempts) return kCmdDisableVoltage;
  if (n.reset_tried && elapsed(now_us, n.last_reset_us) < config_.fault_reset_wait_us)
    return kCmdDisableVoltage;
  // The reset acts on a rising edge of bit 7: it must have been low in the last controlword.
  if ((n.last_controlword & kCwFaultReset) != 0) return kCmdDisableVoltage;
  ++s.fault_resets;
  n.reset_tried = true;
  n.last_reset_us = now_us;
  return kCmdFaultReset;
}

void Cia402DriveBank::send_rpdo(int k, std::uint64_t now_us, bool quick_stop, hal::CanPort& port) {
  Node& n = nodes_[k];
  const Cia402DriveStatus& s = status_.drives[k];
  // Nothing goes to a drive whose state is not known yet: any command could switch off a drive
  // that holds the cable.
  if (!n.have_tpdo) return;
  std::uint16_t cw = kCmdDisableVoltage;
  std::int32_t target = n.position_counts;
  if (quick_stop) {
    cw = kCmdQuickStop;
  } else {
    switch (s.state) {
      case State::kFault:
        cw = fault_controlword(k, now_us);
        break;
      case State::kSwitchOnDisabled:
        cw = kCmdShutdown;
        break;
      case State::kReadyToSwitchOn:
        cw = kCmdSwitchOn;
        break;
      case State::kSwitchedOn:
        cw = kCmdEnableOperation;  // target: the measured position, so the muscle stays put
        break;
      case State::kOperationEnabled: {
        const Drive& d = drives_[k];
        const std::int32_t wanted =
            d.has_target ? rest_length_to_counts(static_cast<double>(d.target_m), units_)
                         : n.setpoint_counts;
        if (s.mode == Mode::kCyclicSyncPosition) {
          // CSP has no profile generator: the drive follows the target as given, so the board
          // moves it at the speed limit (what 0x6081 does in PP), never in a jump.
          cw = kCmdEnableOperation;
          const std::int64_t gap = static_cast<std::int64_t>(wanted) - n.setpoint_counts;
          const std::int64_t step = gap > max_step_counts_
                                        ? max_step_counts_
                                        : (gap < -max_step_counts_ ? -max_step_counts_ : gap);
          n.setpoint_counts = static_cast<std::int32_t>(n.setpoint_counts + step);
        } else {
          // Profile position, single set-point with change set immediately: raise bit 4 with a new
          // target while the drive shows no acknowledge; lower it once the drive acknowledges.
          const bool ack = (n.statusword & kSwSetPointAcknowledge) != 0;
          if (n.setpoint_high) {
            if (ack) n.setpoint_high = false;
          } else if (!ack && wanted != n.setpoint_counts) {
            n.setpoint_high = true;
            n.setpoint_counts = wanted;
          }
          cw = static_cast<std::uint16_t>(kCmdEnableOperation | kCwChangeSetImmediately |
                                          (n.setpoint_high ? kCwNewSetPoint : 0));
        }
        target = n.setpoint_counts;
        break;
      }
      case State::kQuickStopActive:  // released: disable voltage, then the walk from the start
      case State::kNotReadyToSwitchOn:
      case State::kFaultReactionActive:
      case State::kUnknown:
        cw = kCmdDisableVoltage;
        break;
    }
  }
  hal::CanFrame f;
  f.id = static_cast<std::uint16_t>(canopen::kCobRpdo1Base + n.id);
  f.dlc = kRpdo1Bytes;
  f.data[0] = static_cast<std::uint8_t>(cw & 0xFF);
  f.data[1] = static_cast<std::uint8_t>(cw >> 8);
  const auto t = static_cast<std::uint32_t>(target);
  for (int i = 0; i < 4; ++i) f.data[2 + i] = static_cast<std::uint8_t>(t >> (8 * i));
  if (send(f, port)) {
    n.last_controlword = cw;
    ++status_.rpdo_sent;
  }
}

void Cia402DriveBank::step(std::uint64_t now_us, bool quick_stop, hal::CanPort& port) {
  if (!started_) {
    for (int k = 0; k < kDrivesPerBus; ++k) start_bringup(k, now_us);
    started_ = true;
  }
  // A cycle's worth of travel at the speed limit; a stall longer than the feedback timeout moves
  // no further than that.
  const std::uint64_t dt_us = elapsed(now_us, last_step_us_ == 0 ? now_us : last_step_us_);
  const std::uint64_t capped_us = dt_us < feedback_timeout_us_ ? dt_us : feedback_timeout_us_;
  max_step_counts_ = static_cast<std::int32_t>(static_cast<std::uint64_t>(speed_counts_per_s_) *
                                               capped_us / 1'000'000u);
  if (max_step_counts_ < 1) max_step_counts_ = 1;
  last_step_us_ = now_us;
  bool any_running = false;
  // Each drive on its own: one whose bring-up failed neither stops the others nor their quick
  // stop.
  for (int k = 0; k < kDrivesPerBus; ++k) {
    Node& n = nodes_[k];
    Cia402DriveStatus& s = status_.drives[k];
    if (n.restart_due) {
      n.restart_due = false;
      s.bringup_attempts = 0;
      n.retry_wait_us = config_.bringup_retry_us;  // a new drive, as far as the back-off goes
      start_bringup(k, now_us);
    }
    quick_stop_by_sdo(k, quick_stop);
    if (s.phase == BringupPhase::kRetryWait && now_us >= n.retry_at_us && !n.quick_stop_sdo) {
      start_bringup(k, now_us);
    }
    if (s.phase == BringupPhase::kConfiguring) advance_bringup(k, now_us, port);
    if (s.phase == BringupPhase::kRunning) supervise(k, now_us);
    n.sdo.step(now_us, port);
  }
  for (int k = 0; k < kDrivesPerBus; ++k) {
    if (status_.drives[k].phase != BringupPhase::kRunning) continue;
    send_rpdo(k, now_us, quick_stop, port);
    any_running = true;
  }
  // The RPDOs act on this SYNC, and the TPDOs answer it: quick stop reaches the drives now.
  if (any_running) {
    hal::CanFrame sync;
    sync.id = canopen::kCobSync;
    sync.dlc = 0;
    if (send(sync, port)) ++status_.sync_sent;
  }
  report_failure();
  // In every state of the bank (it says the board is alive, which the drives' 0x1016 watches),
  // and last in the batch, so that it never delays the SYNC the RPDOs act on.
  send_heartbeat(now_us, port);

  std::uint32_t aborts = 0, timeouts = 0, failures = own_send_failures_;
  bool all_valid = true;
  for (int k = 0; k < kDrivesPerBus; ++k) {
    const SdoCounters& c = nodes_[k].sdo.counters();
    aborts += c.aborts;
    timeouts += c.timeouts;
    failures += c.send_failures;
    status_.drives[k].feedback_valid = feedback_valid(k, now_us);
    all_valid = all_valid && status_.drives[k].feedback_valid;
  }
  status_.sdo_aborts = aborts;
  status_.sdo_timeouts = timeouts;
  status_.send_failures = failures;
  status_.operational = all_valid;
}

bool Cia402DriveBank::describe(char* buf, std::size_t n) const {
  if (n == 0) return false;
  buf[0] = '\0';
  const Cia402BankStatus& st = status_;
  if (st.failed) {
    switch (st.failure) {
      case BankFailure::kSdoAbort:
      case BankFailure::kSdoTimeout:
        std::snprintf(
            buf, n, "drive bus: bring-up failed: node %u object 0x%04X:%u: %s 0x%08X (%s)",
            st.failed_node, st.failed_index, st.failed_sub, failure_text(st.failure),
            static_cast<unsigned>(st.failed_abort_code), sdo_abort_text(st.failed_abort_code));
        break;
      default:
        std::snprintf(buf, n, "drive bus: bring-up failed: node %u object 0x%04X:%u = 0x%08X: %s",
                      st.failed_node, st.failed_index, st.failed_sub,
                      static_cast<unsigned>(st.failed_value), failure_text(st.failure));
        break;
    }
    return true;
  }
  for (int k = 0; k < kDrivesPerBus; ++k) {
    const Cia402DriveStatus& d = st.drives[k];
    const unsigned node = drive_node_id(k);
    if (d.state == State::kFault) {
      std::snprintf(buf, n, "drive bus: node %u: fault, error code 0x%04X, %d of %d resets tried%s",
                    node, d.error_code, d.fault_resets, config_.fault_reset_attempts,
                    d.fault_resets_exhausted ? ", giving up" : "");
    } else if (d.heartbeat_lost) {
      std::snprintf(buf, n, "drive bus: node %u: heartbeat lost (none for %u ms)", node,
                    static_cast<unsigned>(config_.heartbeat_consumer_timeout_ms));
    } else if (d.pdo_missing && d.phase == BringupPhase::kRunning) {
      std::snprintf(buf, n, "drive bus: node %u: TPDO1 missing (none for %u us)", node,
                    static_cast<unsigned>(feedback_timeout_us_));
    } else if (d.emcy_active) {
      std::snprintf(buf, n, "drive bus: node %u: EMCY 0x%04X active (%u EMCY frames)", node,
                    d.last_emcy_code, static_cast<unsigned>(d.emcy_count));
    } else {
      continue;
    }
    return true;
  }
  return false;
}

}  // namespace sb::fw::cia402
