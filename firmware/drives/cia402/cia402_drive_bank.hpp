#pragma once
// The four CiA 402 drives of one strut on the strut's own drive bus (nodes 1..4; drive k is node
// k + 1), behind hal::MuscleDrive. The board is the bus's CANopen master: it brings each drive up
// (bringup_sequence.hpp) over SDO, one step per control cycle and drive, then runs it with one
// RPDO per drive and one SYNC per cycle, and supervises it (statusword, EMCY, heartbeat, TPDO).
//
// Per cycle: every frame read from the drive bus goes to on_frame(), then step() once, after
// node.step(). No heap, no exceptions; step() is bounded (a handful of frames per drive) and
// never waits for the bus. Documented in firmware/drives/README.md.
#include <array>
#include <cstddef>
#include <cstdint>

#include "firmware/config.hpp"
#include "firmware/drives/cia402/bringup_sequence.hpp"
#include "firmware/drives/cia402/canopen.hpp"
#include "firmware/drives/cia402/cia402_profile.hpp"
#include "firmware/drives/cia402/drive_bus_map.hpp"
#include "firmware/drives/cia402/drive_units.hpp"
#include "firmware/drives/cia402/sdo_client.hpp"
#include "hal/can_frame.hpp"
#include "hal/can_port.hpp"
#include "hal/clock.hpp"
#include "hal/muscle_drive.hpp"

namespace sb::fw::cia402 {

enum class BringupPhase : std::uint8_t {
  kConfiguring,  // NMT and SDO steps (status().drives[k].bringup_step says which)
  kRetryWait,    // the bring-up failed (bringup_failure says why); it starts again after
                 // retry_wait_us, which doubles with each failure up to bringup_retry_max_us
  kRunning,      // NMT operational, PDOs and SYNC running; the 402 walk and supervision
};

enum class BankFailure : std::uint8_t {
  kNone,
  kSdoAbort,              // the drive aborted an SDO transfer: failed_abort_code says why
  kSdoTimeout,            // no answer, sdo_retries + 1 times
  kNotCia402,             // 0x1000's profile is not 402: failed_value is the device type
  kNoPositionMode,        // 0x6502 offers neither CSP nor PP: failed_value is 0x6502
  kRatedCurrentMismatch,  // 0x6075 (failed_value, mA) is not the config's rated current
};

struct Cia402DriveStatus {
  State state = State::kUnknown;  // from the last TPDO's statusword
  std::uint16_t statusword = 0;
  canopen::NmtState nmt = canopen::NmtState::kBootUp;  // from the last heartbeat
  bool nmt_heard = false;
  BringupPhase phase = BringupPhase::kConfiguring;
  int bringup_step = 0;
  int bringup_attempts = 0;  // bring-ups started since the last boot-up message or board start
  // The last bring-up failed and the drive is not running yet; the wait before the next attempt.
  bool bringup_failed = false;
  BankFailure bringup_failure = BankFailure::kNone;
  std::uint32_t retry_wait_us = 0;
  Mode mode = Mode::kProfilePosition;
  std::uint16_t error_code = 0;  // the last 0x603F read after a fault
  std::uint32_t faults = 0;      // times the statusword entered fault
  std::uint32_t emcy_count = 0;
  std::uint16_t last_emcy_code = 0;
  std::uint8_t last_emcy_error_register = 0;
  bool emcy_active = false;  // the last EMCY's error register was not 0: an error is present
  bool heartbeat_lost = false;
  bool pdo_missing = false;
  int fault_resets = 0;  // tried in this run of faults (restarts after fault_count_reset_us)
  bool fault_resets_exhausted = false;
  bool feedback_valid = false;
};

struct Cia402BankStatus {
  std::array<Cia402DriveStatus, kDrivesPerBus> drives{};
  bool operational = false;  // all four drives' feedback valid
  // Some drive's last bring-up failed and it is not running yet (its bring-up is retried); the
  // failed_* fields are the first such drive's failure.
  bool failed = false;
  BankFailure failure = BankFailure::kNone;
  std::uint8_t failed_node = 0;
  std::uint16_t failed_index = 0;
  std::uint8_t failed_sub = 0;
  std::uint32_t failed_abort_code = 0;
  std::uint32_t failed_value = 0;
  std::uint32_t sdo_aborts = 0;
  std::uint32_t sdo_timeouts = 0;
  std::uint32_t emcy_frames = 0;
  std::uint32_t sync_sent = 0;
  std::uint32_t heartbeats_sent = 0;  // the board's own (0x700 + kMasterNodeId)
  // Quick stops written by SDO (0x6040) to drives whose bring-up failed, and answered.
  std::uint32_t quick_stops_by_sdo = 0;
  std::uint32_t rpdo_sent = 0;
  std::uint32_t tpdo_received = 0;
  std::uint32_t send_failures = 0;
};

class Cia402DriveBank {
 public:
  Cia402DriveBank(const hal::Clock& clock, const DriveConfig& config,
                  const RestLengthLimits& limits, std::uint32_t feedback_timeout_us);
  Cia402DriveBank(const Cia402DriveBank&) = delete;
  Cia402DriveBank& operator=(const Cia402DriveBank&) = delete;

  // For StrutHardware::drives; drive k = node k + 1.
  std::array<hal::MuscleDrive*, kDrivesPerBus> drive_pointers();
  hal::MuscleDrive& drive(int k) { return drives_[static_cast<std::size_t>(k)]; }

  // Every frame read from the drive bus this cycle; frames of other nodes or services are ignored.
  void on_frame(const hal::CanFrame& frame);

  // Once per control cycle after node.step(): advances bring-up and supervision and sends what
  // this cycle needs (NMT/SDO during bring-up; RPDO1 per drive and one SYNC when running; the
  // board's heartbeat every drive.master_heartbeat_ms, whatever the drives' state).
  // quick_stop (the board's e-stop latch) sends quick stop to all four drives in this step and
  // keeps them from being enabled: by RPDO to the running ones, by SDO (0x6040) to those whose
  // bring-up failed, once per retry wait; when it goes false the drives are walked back to
  // enabled.
  void step(std::uint64_t now_us, bool quick_stop, hal::CanPort& drive_port);

  const Cia402BankStatus& status() const { return status_; }

  // One line for strut-fw's stderr: the bank's failure, else the first drive's problem; false
  // (and buf empty) when there is none.
  bool describe(char* buf, std::size_t n) const;

 private:
  class Drive final : public hal::MuscleDrive {
   public:
    void command_rest_length(float target_m) override;
    hal::MuscleFeedback feedback() const override;

    const Cia402DriveBank* bank = nullptr;
    int k = 0;
    float target_m = 0.0f;
    bool has_target = false;
  };

  // What the board keeps per drive beyond its status.
  struct Node {
    std::uint8_t id = 1;
    SdoClient sdo;
    BringupPlan plan;
    int step = 0;
    std::uint64_t retry_at_us = 0;
    std::uint32_t retry_wait_us = 0;  // the next failure's wait (the back-off)
    // The failure that sent it to kRetryWait: step, abort code or value read.
    int failed_step = 0;
    std::uint32_t failed_abort_code = 0;
    std::uint32_t failed_value = 0;
    // Quick stop by SDO while the bring-up waits: in flight on the SDO channel / done this wait.
    bool quick_stop_sdo = false;
    bool quick_stop_sent = false;
    bool restart_due = false;  // a boot-up message while running: bring it up again
    // Last TPDO.
    bool have_tpdo = false;
    std::uint16_t statusword = 0;
    std::int32_t position_counts = 0;
    std::int16_t current_permille = 0;
    std::uint64_t tpdo_us = 0;
    std::uint64_t running_since_us = 0;
    // Heartbeat watch, from the write of 0x1017 on.
    bool heartbeat_watched = false;
    std::uint64_t heartbeat_us = 0;
    // Commands.
    std::int32_t hold_counts = 0;  // where the drive was when it was last not enabled
    bool was_enabled = false;
    std::uint64_t enabled_since_us = 0;
    bool setpoint_high = false;  // PP: new set-point (bit 4) raised, acknowledge awaited
    std::int32_t setpoint_counts = 0;
    std::uint16_t last_controlword = 0;
    // Fault handling.
    bool in_fault = false;
    bool error_code_due = false;
    bool reading_error_code = false;
    bool reset_tried = false;  // a fault reset was sent in this fault
    std::uint64_t last_reset_us = 0;
  };

  void start_bringup(int k, std::uint64_t now_us);
  void advance_bringup(int k, std::uint64_t now_us, hal::CanPort& port);
  void fail(int k, std::uint64_t now_us, BankFailure why, std::uint32_t abort_code,
            std::uint32_t value);
  void quick_stop_by_sdo(int k, bool quick_stop);
  void report_failure();
  void supervise(int k, std::uint64_t now_us);
  std::uint16_t fault_controlword(int k, std::uint64_t now_us);
  void send_rpdo(int k, std::uint64_t now_us, bool quick_stop, hal::CanPort& port);
  bool send(const hal::CanFrame& f, hal::CanPort& port);
  void send_heartbeat(std::uint64_t now_us, hal::CanPort& port);
  bool feedback_valid(int k, std::uint64_t now_us) const;
  void on_emcy(int k, const hal::CanFrame& f);
  void on_tpdo(int k, const hal::CanFrame& f);
  void on_heartbeat(int k, const hal::CanFrame& f);

  const hal::Clock& clock_;
  DriveConfig config_;
  RestLengthLimits limits_;
  DriveUnits units_;
  std::uint32_t feedback_timeout_us_;
  std::uint32_t heartbeat_timeout_us_;
  std::array<Drive, kDrivesPerBus> drives_{};
  std::array<Node, kDrivesPerBus> nodes_{};
  Cia402BankStatus status_{};
  std::uint32_t own_send_failures_ = 0;
  bool started_ = false;
  std::uint32_t speed_counts_per_s_ = 0;
  std::int32_t max_step_counts_ = 1;  // CSP: the most the target moves in this step
  std::uint64_t last_step_us_ = 0;
  // The board's heartbeat: due at next_heartbeat_us_ (the first in the first step).
  std::uint64_t master_heartbeat_us_;
  std::uint64_t next_heartbeat_us_ = 0;
};

}  // namespace sb::fw::cia402
