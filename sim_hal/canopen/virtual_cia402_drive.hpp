#pragma once
// One virtual CiA 402 servo drive on a drive bus: a CiA 301 node (NMT, SDO server, PDOs, SYNC,
// heartbeat, EMCY) with the CiA 402 power state machine and a position controller that commands
// its muscle's motor (rest length) and reads back the rest length and tension through the winch
// mechanics. Written from the specs' tables, not from the board's master. See README.md for the
// objects, defaults and every choice the specs leave open.
#include <cstdint>
#include <vector>

#include "firmware/drives/cia402/canopen.hpp"
#include "firmware/drives/cia402/cia402_profile.hpp"
#include "hal/can_frame.hpp"
#include "hal/drive_mechanics.hpp"
#include "sim_hal/canopen/cia402_state_machine.hpp"
#include "sim_hal/canopen/object_dictionary.hpp"
#include "sim_hal/canopen/pdo.hpp"
#include "sim_hal/canopen/sdo_server.hpp"

namespace sb::sim {

// The winch between the drive's motor and its cable (defaults: hal/drive_mechanics.hpp).
struct VirtualDriveMechanics {
  double spool_radius_m = hal::kSpoolRadius_m;
  double gear_ratio = hal::kGearRatio;
  double encoder_counts_per_motor_rev = hal::kEncoderCountsPerMotorRev;
  double torque_constant_NmPerA = hal::kTorqueConstant_NmPerA;
  double rated_current_A = hal::kMotorRatedCurrent_A;

  double counts_per_m() const;
};

struct VirtualDriveConfig {
  std::uint8_t node_id = 1;
  bool offers_csp = true;  // 0x6502 bit 7; profile position is always offered
  VirtualDriveMechanics mechanics{};

  // Powers up in "fault" with this code in 0x603F. Persistent: a fault reset does not clear it
  // (the fault is still present); otherwise the first fault reset does.
  bool power_up_in_fault = false;
  std::uint16_t power_up_error_code = 0x5000;  // device hardware
  bool power_up_fault_persistent = false;

  // Scheduled injections, in seconds after power-on (the first tick or frame); < 0 = none. Each
  // fires once.
  double fault_at_s = -1.0;
  std::uint16_t fault_code = 0x2310;  // continuous over-current
  double heartbeat_lost_at_s = -1.0;
  double emcy_at_s = -1.0;
  std::uint16_t emcy_code = 0x4210;  // excess temperature, device (no state change)
  // An injected EMCY's error (scheduled or send_emcy) stays present, in 0x1001, this long; then
  // the error-reset EMCY (0x0000). 0: cleared at the next tick.
  double emcy_duration_s = 0.0;
  // Every SDO access to this index (0 = none) is answered with this abort while the node is
  // pre-operational, i.e. during bring-up.
  std::uint16_t sdo_abort_on = 0;
  std::uint32_t sdo_abort_code = static_cast<std::uint32_t>(fw::canopen::SdoAbort::kGeneralError);

  // Drive parameters the profile leaves to the device.
  std::uint32_t sdo_timeout_ms = 1000;
  std::uint32_t max_motor_speed_rpm = 10'000;  // 0x6080 default (0.3 m/s of cable)
  double quick_stop_deceleration_mps2 = 3.0;   // quick stop and fault reaction ramp
  double following_error_window_m = 0.02;      // statusword bit 13 beyond this lag
  double initial_rest_length_m = 0.85;         // measured before the first set_measured
};

struct VirtualDriveStats {
  std::uint64_t sdo_requests = 0;
  std::uint64_t sdo_aborts_sent = 0;
  std::uint64_t rpdos_received = 0;
  std::uint64_t tpdos_sent = 0;
  std::uint64_t emcy_sent = 0;
  std::uint64_t faults = 0;
  std::uint64_t heartbeats_sent = 0;
};

class VirtualCia402Drive {
 public:
  // Throws std::invalid_argument for a node id outside 1..127.
  explicit VirtualCia402Drive(const VirtualDriveConfig& config);
  VirtualCia402Drive(const VirtualCia402Drive&) = delete;  // the dictionary's rules refer to it
  VirtualCia402Drive& operator=(const VirtualCia402Drive&) = delete;

  // A frame from its bus (NMT, SYNC, its SDO requests, its RPDOs; others ignored); replies and
  // SYNC-triggered TPDOs are appended to out.
  void on_frame(const hal::CanFrame& frame, std::uint64_t now_us, std::vector<hal::CanFrame>& out);
  // Heartbeat producer, SDO timeout, scheduled faults, motion; called every control cycle.
  void tick(std::uint64_t now_us, std::vector<hal::CanFrame>& out);

  // The motor coupling. Hold (= the measured rest length) unless operation is enabled or a
  // quick stop / fault reaction ramp is running.
  double commanded_rest_length_m() const;
  // Whether the power stage makes torque: operation enabled, quick stop active (its ramp, or
  // holding with option 6), a fault reaction's ramp. Off in every other state: the motor is held
  // by its gear only (sim::Motor::unpowered).
  bool motor_powered() const;
  void set_measured(double rest_length_m, double tension_N, bool stalled);

  // Injection on command. A fault: fault reaction active, 0x603F = code, EMCY (sent on the next
  // tick or frame), then fault. send_emcy: an error present for emcy_duration_s, no state change.
  void inject_fault(std::uint16_t error_code);
  void set_heartbeat_lost(bool lost);
  void send_emcy(std::uint16_t code, std::vector<hal::CanFrame>& out);

  fw::cia402::State state() const { return sm_.state(); }
  fw::canopen::NmtState nmt_state() const { return nmt_; }
  const VirtualDriveStats& stats() const { return stats_; }
  std::uint8_t node_id() const { return config_.node_id; }
  std::uint16_t statusword() const;
  const ObjectDictionary& dictionary() const { return od_; }

 private:
  void build_dictionary();
  void power_on();
  void handle_nmt(const hal::CanFrame& frame, std::vector<hal::CanFrame>& out);
  void handle_sync(std::vector<hal::CanFrame>& out);
  void handle_sdo(const hal::CanFrame& frame, std::vector<hal::CanFrame>& out);
  void apply_controlword(std::uint16_t cw);
  void after_transition(fw::cia402::State before);
  void start_fault(std::uint16_t code);
  void on_heartbeat_event();
  void apply_internal_command(std::uint16_t controlword);
  void update_motion(std::uint64_t now_us);
  void update_feedback();
  void run_schedule(std::vector<hal::CanFrame>& out);
  void flush(std::vector<hal::CanFrame>& out);
  hal::CanFrame emcy_frame(std::uint16_t code) const;
  void set_error_register();
  void raise_transient_error(std::uint16_t code, std::uint64_t clear_at_us);
  void clear_error(std::uint8_t& source);
  fw::cia402::Mode mode() const;
  double speed_limit_counts_per_s() const;
  std::int32_t clamp_to_limits(std::int32_t target, bool& clamped) const;
  double since_power_on_s() const;

  VirtualDriveConfig config_;
  double counts_per_m_;
  ObjectDictionary od_;
  SdoServer sdo_;
  Cia402StateMachine sm_;
  PdoObjects rpdo_{fw::canopen::kObjRpdoCommBase, fw::canopen::kObjRpdoMappingBase, OdPdo::kRx};
  PdoObjects tpdo_{fw::canopen::kObjTpdoCommBase, fw::canopen::kObjTpdoMappingBase, OdPdo::kTx};

  fw::canopen::NmtState nmt_ = fw::canopen::NmtState::kBootUp;
  std::vector<hal::CanFrame> pending_;  // frames raised outside on_frame / tick (EMCY, boot-up)
  bool powered_ = false;
  std::uint64_t now_us_ = 0;
  std::uint64_t power_on_us_ = 0;
  std::uint64_t next_heartbeat_us_ = 0;
  bool heartbeat_lost_ = false;
  bool fault_fired_ = false, heartbeat_loss_fired_ = false, emcy_fired_ = false;
  // 0x1001 is the union of the errors present: a fault (until its reset), a heartbeat event
  // (until the heartbeat returns), a transient error (an injected EMCY, a PDO length error).
  std::uint8_t fault_register_ = 0;
  std::uint8_t consumer_register_ = 0;
  std::uint8_t transient_register_ = 0;
  std::uint64_t transient_clear_at_us_ = 0;
  // Heartbeat consumer (0x1016 sub 1).
  bool consumer_seen_ = false;
  bool consumer_event_ = false;
  std::uint64_t consumer_last_us_ = 0;

  // RPDO data waiting for the next SYNC (CiA 301: synchronous RPDOs are actuated at SYNC).
  bool rpdo_pending_ = false;
  hal::CanFrame rpdo_frame_{};
  bool unpacking_rpdo_ = false;
  bool rpdo_has_controlword_ = false;
  std::uint16_t rpdo_controlword_ = 0;

  // Motion, in encoder counts.
  double measured_counts_ = 0.0;
  double tension_N_ = 0.0;
  bool stalled_ = false;
  double command_counts_ = 0.0;
  double velocity_counts_per_s_ = 0.0;
  bool driving_ = false;  // the command is the drive's, not the hold
  std::uint64_t last_motion_us_ = 0;
  bool motion_clock_started_ = false;
  double goal_counts_ = 0.0;  // CSP: the actuated target; PP: the set-point being run
  bool internal_limit_ = false;
  bool ramp_done_ = false;
  // PP: the set-point handshake.
  std::uint16_t previous_cw_ = 0;
  bool setpoint_ack_ = false;
  bool pp_buffered_ = false;
  double pp_buffered_goal_ = 0.0;
  bool pp_buffered_clamped_ = false;

  VirtualDriveStats stats_;
};

}  // namespace sb::sim
