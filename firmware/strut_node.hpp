#pragma once
// One strut board: reads its two endcaps, shares its contact bits and state over CAN, estimates
// the base face from all twelve bits, picks the flop edge toward the navigator's goal, and drives
// its four muscles with the pooled policies, behind the safety guard. Built on hal interfaces
// only; step() runs at 100 Hz without allocating, blocking or throwing.
#include <array>
#include <cstdint>

#include "firmware/command/command_server.hpp"
#include "firmware/common/freshness.hpp"
#include "firmware/common/vec3.hpp"
#include "firmware/config.hpp"
#include "firmware/control/agents.hpp"
#include "firmware/control/flop_edge.hpp"
#include "firmware/control/pool.hpp"
#include "firmware/control/pool_trust.hpp"
#include "firmware/control/recovery.hpp"
#include "firmware/control/recovery_kind.hpp"
#include "firmware/protocol/frame_sink.hpp"
#include "firmware/protocol/messages.hpp"
#include "firmware/safety/estop_latch.hpp"
#include "firmware/safety/fault_word.hpp"
#include "firmware/safety/rx_checks.hpp"
#include "firmware/safety/target_guard.hpp"
#include "firmware/state/contact_assembler.hpp"
#include "firmware/state/face_estimator.hpp"
#include "firmware/upload/upload_server.hpp"
#include "hal/can_port.hpp"
#include "hal/clock.hpp"
#include "hal/endcap_sensor.hpp"
#include "hal/entropy.hpp"
#include "hal/muscle_drive.hpp"
#include "hal/policy_store.hpp"

namespace sb::fw {

inline constexpr int kEndcapsPerStrut = 2;

struct StrutHardware {
  hal::CanPort& can;
  hal::Clock& clock;
  // In topo::kStrutMuscles[strut] order: drives[k] moves cable kStrutMuscles[strut][k].
  std::array<hal::MuscleDrive*, topo::kMusclesPerStrut> drives{};
  // endcaps[0] is node 2*strut, endcaps[1] node 2*strut + 1.
  std::array<hal::EndcapSensor*, kEndcapsPerStrut> endcaps{};
  hal::PolicyStore& store;
  // What the signed commands' challenges are drawn from; without it the board takes none.
  hal::Entropy* entropy = nullptr;
};

enum class PoolSource : std::uint8_t { kBuiltIn, kStore };

struct StrutTelemetry {
  std::uint32_t cycle_count = 0;
  ContactSnapshot contacts{};
  std::uint8_t unknown_struts = 0x3F;  // bit r: strut r's contact bits are unknown
  FaceEstimate face{};
  bool goal_fresh = false;
  Vec3f goal_body{};
  int flop_state = kNoFlopState;
  StrutTargets policy_targets_m{};  // what the pool asks for; meaningful when flop_state is known
  MuscleCommands commands{};        // what the drives were told
  std::uint8_t fault_word = 0;      // as in the status frame
  RecoveryKind recovery = RecoveryKind::kNone;  // as in the status frame
  bool recovery_gave_up = false;                // as in the status frame
  int recovery_attempt = 0;                     // 1.. within the current recovery
  RecoveryCounters recoveries{};                // since boot
  bool drives_settled = false;                  // as in the status frame
  std::uint8_t fault_history = 0;               // every bit seen since the last clear faults
  bool estop_latched = false;                   // by an estop frame, until a signed clear faults
  bool estop_boot_held = false;  // held since boot until the robot is seen clear (estop_latch.hpp)
  bool estop_holds = false;      // latched, boot-held, or the store does not hold the state yet
  std::uint8_t estop_source = kEstopSourceNone;  // who stopped it, as in the heartbeat
  SafetyState safety_boot_state = SafetyState::kRecordMissing;  // the store's record at init()
  bool safety_write_failed = false;    // the last write of the safety record failed
  std::uint32_t estop_unreadable = 0;  // e-stop-class frames that could not be read (they latch)
  std::uint32_t clears_overtaken = 0;  // clears carried out while an e-stop frame came: held
  PoolSource pool_source = PoolSource::kBuiltIn;
  PoolError pool_error = PoolError::kNoActiveSlot;  // why the store's pool is not in use, or kOk
  std::uint32_t pool_version = 0;
  std::uint32_t pool_crc32 = 0;
  std::uint8_t status_sequence = 0;
  std::uint32_t rx_frames = 0;
  std::uint32_t rx_rejected = 0;  // accepted by the filters but malformed
  std::uint32_t tx_failures = 0;
  // Receive discipline (rx_checks.hpp): what the checks where frames enter counted; every count
  // but the jumps and the e-stop's is of frames not taken.
  SequenceCounters peer_status_sequence{};  // the peers' status frames, over all peers
  SequenceCounters goal_sequence{};
  SequenceCounters estop_sequence{};  // counted only: a stop is always taken
  std::uint32_t goal_rate_refused = 0;
  std::uint32_t command_rate_refused = 0;     // signed-command frames
  std::uint32_t pool_query_rate_refused = 0;  // pool_query frames
  std::uint32_t rx_out_of_range = 0;          // well formed, but a value outside its range
  std::uint32_t rx_bound_cycles = 0;          // cycles that stopped draining at the bound
  // Status frames with this board's own strut id: another node claims it.
  std::uint32_t duplicate_id_frames = 0;
  bool duplicate_id = false;  // one heard within the heartbeat period
};

class StrutNode {
 public:
  StrutNode(int strut_id, const StrutHardware& hardware, const Pool& builtin_pool,
            const FirmwareConfig& config = {});

  // Sets the CAN filters and loads the active pool from the store, falling back to the built-in
  // pool when the store's is missing or bad. Call once before step(); it may touch storage.
  // Returns false when the port refused the filters (the node then still works, unfiltered).
  bool init();

  // One 10 ms control cycle.
  void step();

  const StrutTelemetry& telemetry() const { return telemetry_; }
  const Pool& active_pool() const { return pool_; }
  int strut_id() const { return strut_; }
  // The id given to the constructor is a strut id (0..5); a node without one never runs:
  // init() returns false and step() does nothing.
  bool valid_id() const { return valid_id_; }

  // Optional receiver of this strut's drive feedback and endcap-sensor frames; nullptr to detach.
  // Attach it before init(): only then is the filter for the endcap frames set.
  void set_frame_sink(FrameSink* sink) { sink_ = sink; }

  // How stored pools are verified: without it (the default) the board trusts no key and so runs
  // only its built-in pool. Set it before init(), which also adopts the store's rotated key.
  void set_pool_trust(const hal::SignatureVerifier* verifier, const hal::PublicKey& robot_key) {
    trust_.verifier = verifier;
    trust_.robot_key = robot_key;
  }
  // The keys in use (robot key, and the store's second key once init() accepted it): what an
  // upload checks a record against (store_pool_record).
  const PoolTrust& pool_trust() const { return trust_; }
  // The image's version (strut-fw: app::kFirmwareVersionId). A board given one sends a heartbeat
  // with it every second from 1 s after init(), so a host reads it off the bus; without one (the
  // in-process simulation) it sends none, and the simulated bus carries what it always did.
  void set_firmware_version(std::uint16_t version) {
    firmware_version_ = version;
    announce_version_ = true;
  }
  // The policy-pool upload over CAN: what it received and stored.
  const UploadServer& upload() const { return upload_; }
  // The signed commands (activate, roll back, built-in pool, clear faults).
  const CommandServer& commands() const { return command_; }
  // Where store writes and signature checks run, away from step() (default: inline, for tests and
  // simulated time). Set it before init().
  void set_background_worker(hal::BackgroundWorker& worker) {
    worker_ = &worker;
    upload_.set_worker(worker);
    command_.set_worker(worker);
  }

 private:
  // Writes the e-stop latch's record on the worker when the store does not hold it yet.
  struct SafetyWriteJob final : hal::BackgroundJob {
    explicit SafetyWriteJob(hal::PolicyStore& s) : store(s) {}
    void run() override { ok = write_persisted_estop(store, record); }
    hal::PolicyStore& store;
    EstopRecord record{};
    std::uint32_t generation = 0;
    bool ok = false;
  };

  void drain_bus();
  void handle_frame(const hal::CanFrame& frame);
  void on_estop_frame(const hal::CanFrame& frame, std::uint64_t rx_us);
  void persist_estop(std::uint64_t now_us);
  void on_status(const proto::StrutStatusMsg& msg, std::uint64_t rx_us);
  void on_goal(const proto::GoalMsg& msg, std::uint64_t rx_us);
  bool read_endcaps(std::uint64_t now_us);
  bool read_feedback(std::uint64_t now_us,
                     std::array<hal::MuscleFeedback, topo::kMusclesPerStrut>& feedback);
  FaceEstimate follow_leader(FaceEstimate mine, std::uint64_t now_us);
  void send_status();
  void send_heartbeat(std::uint64_t now_us);
  // Whether no muscle moved more than settled_tolerance_m over the settle window.
  bool note_settled(const std::array<hal::MuscleFeedback, topo::kMusclesPerStrut>& feedback,
                    bool feedback_ok);
  // Strut's status frame arrived, and within status_timeout_us.
  bool peer_fresh(int strut, std::uint64_t now_us) const;
  // Own (as published last cycle) and every fresh peer's drives_settled.
  bool all_settled(std::uint64_t now_us) const;
  bool any_peer_fresh(std::uint64_t now_us) const;
  // RecoveryInputs::join_stall_rank: the stalled-flop attempt on `face` that more boards reported
  // last cycle than reported this board's own (recovery, flop state), or -1.
  int stall_rank_to_join(int face, std::uint64_t now_us) const;
  // A peer's status frame with the e-stop bit arrived within status_timeout_us.
  bool peer_reports_estop(std::uint64_t now_us) const;
  void load_pool();
  void apply_boot_pool(const BootPool& boot);
  void clear_faults();
  void note_bus_counters();

  int strut_;
  bool valid_id_ = false;
  StrutHardware hw_;
  FirmwareConfig config_;
  Pool builtin_;
  bool builtin_valid_ = false;
  Pool pool_{};
  PoolTrust trust_{};
  bool pool_fault_ = false;
  PoolError key_error_ = PoolError::kEmpty;  // of the store's key record, at init()
  bool initialised_ = false;
  bool announce_version_ = false;
  std::uint16_t firmware_version_ = 0;
  std::uint64_t init_us_ = 0;
  std::uint64_t next_heartbeat_us_ = 0;
  std::uint8_t heartbeat_sequence_ = 0;

  ContactAssembler contacts_;
  FaceEstimator faces_;
  EstopLatch estop_;
  hal::BackgroundWorker* worker_ = &hal::inline_worker();
  SafetyWriteJob safety_job_;
  bool safety_job_started_ = false;
  TargetGuard guard_;
  RecoverySupervisor recovery_;
  FrameSink* sink_ = nullptr;
  UploadServer upload_;
  CommandServer command_;

  proto::GoalMsg goal_{};
  RxStamp goal_rx_;
  SequenceCheck goal_seq_;
  RateLimit goal_rate_{kGoalPeriod_us, kGoalFramesPerPeriod};
  RateLimit command_rate_{kStatusPeriod_us, kCommandFramesPerCycle};
  RateLimit pool_query_rate_{kStatusPeriod_us, kPoolQueryFramesPerCycle};
  SequenceCheck estop_seq_;
  std::uint8_t estop_seq_source_ = kEstopSourceNone;  // whose numbers estop_seq_ follows
  std::array<SequenceCheck, topo::kRods> status_seq_{};
  RxStamp duplicate_rx_;  // a status frame with this board's id
  bool own_lo_ = false;
  bool own_hi_ = false;
  bool own_valid_ = false;
  std::array<hal::ContactReading, kEndcapsPerStrut> last_valid_reading_{};
  // The face each strut last reported in its status frame, and when it arrived.
  std::array<int, topo::kRods> reported_face_{kNoFace, kNoFace, kNoFace, kNoFace, kNoFace, kNoFace};
  std::array<RxStamp, topo::kRods> reported_rx_{};
  std::array<bool, topo::kRods> reported_settled_{};
  RxStamp peer_estop_rx_;  // a peer's status frame with the e-stop bit, taken or not
  std::array<RecoveryKind, topo::kRods> reported_recovery_{};
  std::array<int, topo::kRods> reported_flop_state_{kNoFlopState, kNoFlopState, kNoFlopState,
                                                    kNoFlopState, kNoFlopState, kNoFlopState};
  // Rest lengths of the last kSettleRing cycles, per muscle, for the settled test.
  static constexpr int kSettleRing = 16;
  std::array<std::array<float, topo::kMusclesPerStrut>, kSettleRing> settle_ring_{};
  int settle_window_cycles_ = 1;
  int settle_count_ = 0;  // valid entries, up to the window
  int settle_head_ = 0;
  bool settled_ = false;            // this cycle's
  bool settled_published_ = false;  // the one in the last status frame
  bool published_ = false;          // own_* have been sent in a status frame
  std::uint64_t published_us_ = 0;
  bool bus_error_ = false;
  hal::CanErrorCounters last_counters_{};

  std::array<std::uint8_t, hal::kPolicySlotBytes> slot_buffer_{};
  StrutTelemetry telemetry_{};
};

}  // namespace sb::fw
