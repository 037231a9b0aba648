#include "firmware/app/strut_fw.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>
#include <optional>

#include "firmware/app/batched_can_port.hpp"
#include "firmware/app/board_store.hpp"
#include "firmware/app/board_watchdog.hpp"
#include "firmware/app/cycle_clock.hpp"
#include "firmware/app/cycle_pacer.hpp"
#include "firmware/app/drive_bus_log.hpp"
#include "firmware/app/realtime.hpp"
#include "firmware/app/receive_stats.hpp"
#include "firmware/app/run_stats.hpp"
#include "firmware/app/shutdown_signal.hpp"
#include "firmware/app/thread_worker.hpp"
#include "firmware/app/version_info.hpp"
#include "firmware/app/watchdog_kicker.hpp"
#include "firmware/drives/can_endcap_sensor_pair.hpp"
#include "firmware/drives/can_muscle_drive_bank.hpp"
#include "firmware/drives/cia402/cia402_drive_bank.hpp"
#include "firmware/drives/frame_fanout.hpp"
#include "firmware/strut_node.hpp"
#include "hal/linux/getrandom_entropy.hpp"
#include "hal/linux/monotonic_clock.hpp"
#include "hal/linux/socketcan_port.hpp"
#include "hal/linux/sodium_signature_verifier.hpp"
#include "policies/generated_key.hpp"
#include "policies/generated_pool.hpp"

namespace sb::fw::app {
namespace {

constexpr int kExitOk = 0;
constexpr int kExitRuntime = 1;
constexpr int kExitSetup = 2;
// How long a cycle's frames may wait for room in the transmit queue: a small share of the 10 ms
// period, so a congested bus costs frames rather than the schedule.
constexpr std::uint32_t kSendBudget_us = 1000;

// Opens iface, saying on stderr why it failed (null) or what its socket layer refused (opened
// with fallbacks). what: what the bus is for, the lines' prefix ("" for the robot bus).
std::unique_ptr<hal::SocketCanPort> open_bus(const char* iface, const char* what) {
  hal::SocketCanOpenResult opened = hal::SocketCanPort::open(iface);
  if (!opened.port) {
    std::fprintf(stderr, "strut-fw: %s%s\n", what, opened.error.message());
    return nullptr;
  }
  if (opened.warning.failed()) {
    std::fprintf(stderr, "strut-fw: warning: %s%s\n", what, opened.warning.message());
  }
  return std::move(opened.port);
}

bool report(const StrutFwArgs& args, const RunStats& stats) {
  if (args.stats_json == nullptr) return write_stats_json(stderr, stats);
  std::FILE* f = std::fopen(args.stats_json, "w");
  if (f == nullptr) {
    std::fprintf(stderr, "strut-fw: cannot write stats to %s: %s\n", args.stats_json,
                 std::strerror(errno));
    return false;
  }
  const bool ok = write_stats_json(f, stats);
  return std::fclose(f) == 0 && ok;
}

// One stderr line per answered clear faults (carried out or refused, and why): who released the
// robot, or tried to, is in the board's log. Only on an answer, so it costs the loop nothing else.
class ClearFaultsLog {
 public:
  void after_step(const StrutNode& node, std::FILE* log) {
    const CommandStats& c = node.commands().stats();
    const std::uint32_t answered = c.done + c.refused;
    if (answered == answered_) return;
    answered_ = answered;
    if (c.last_command != command::Command::kClearFaults) return;
    if (c.last_result == command::Result::kDone) {
      ++done_;
      std::fprintf(log,
                   "strut-fw: strut %d: clear faults carried out (signed, its challenge used up)\n",
                   node.strut_id());
    } else {
      std::fprintf(log, "strut-fw: strut %d: clear faults refused: %s%s\n", node.strut_id(),
                   command::to_string(c.last_result),
                   c.last_result == command::Result::kEstopAsserted
                       ? " (a stop source still repeats its estop frame)"
                       : "");
    }
  }
  std::uint64_t done() const { return done_; }

 private:
  std::uint32_t answered_ = 0;
  std::uint64_t done_ = 0;
};

// One stderr line when another node starts sending status frames with this board's strut id, and
// one when it stops: two boards on one id mix their contact bits in every peer's word.
class DuplicateIdLog {
 public:
  void after_step(const StrutNode& node, std::FILE* log) {
    const bool now = node.telemetry().duplicate_id;
    if (now == duplicate_) return;
    duplicate_ = now;
    std::fprintf(log,
                 now ? "strut-fw: strut %d: another node sends status frames with this strut id\n"
                     : "strut-fw: strut %d: no status frames with this strut id from another node "
                       "any more\n",
                 node.strut_id());
  }

 private:
  bool duplicate_ = false;
};

// One stderr line when the store stops keeping the e-stop record (the board holds, latched, and
// retries) and when it keeps it again, and one per clear overtaken by an e-stop frame.
class SafetyLog {
 public:
  // Without a store the start already said why the board is stopped.
  explicit SafetyLog(bool has_store) : has_store_(has_store) {}
  void after_step(const StrutNode& node, std::FILE* log) {
    const StrutTelemetry& t = node.telemetry();
    if (has_store_ && t.safety_write_failed != write_failed_) {
      write_failed_ = t.safety_write_failed;
      std::fprintf(log,
                   write_failed_ ? "strut-fw: strut %d: the store could not keep the e-stop "
                                   "record; latched, retrying every second\n"
                                 : "strut-fw: strut %d: the store keeps the e-stop record again\n",
                   node.strut_id());
    }
    if (t.clears_overtaken != overtaken_) {
      overtaken_ = t.clears_overtaken;
      std::fprintf(log,
                   "strut-fw: strut %d: an e-stop frame came while a clear faults was carried "
                   "out; still latched\n",
                   node.strut_id());
    }
  }

 private:
  bool has_store_;
  bool write_failed_ = false;
  std::uint32_t overtaken_ = 0;
};

// What the node's state says at the end of the run: faults, the e-stop latch and its record, the
// pool it runs.
void note_node_state(const StrutNode& node, RunStats& stats) {
  const StrutTelemetry& t = node.telemetry();
  stats.fault_word = t.fault_word;
  stats.fault_history = t.fault_history;
  stats.estop_latched = t.estop_latched;
  stats.estop_boot_held = t.estop_boot_held;
  stats.estop_source = t.estop_source;
  stats.safety_boot_state = to_string(t.safety_boot_state);
  stats.safety_write_failed = t.safety_write_failed;
  stats.estop_unreadable = t.estop_unreadable;
  stats.clears_overtaken = t.clears_overtaken;
  stats.clears_refused_estop = node.commands().stats().clears_refused_estop;
  stats.pool_version = t.pool_version;
  stats.pool_crc32 = t.pool_crc32;
  stats.pool_source = t.pool_source == PoolSource::kStore ? "store" : "builtin";
}

}  // namespace

void report_safety(const StrutTelemetry& t, const StrutFwArgs& args, std::FILE* log) {
  const int strut = args.strut;
  switch (t.safety_boot_state) {
    case SafetyState::kOk:
      if (t.estop_latched) {
        std::fprintf(log,
                     "strut-fw: strut %d: e-stop latched before this start (source %u); held "
                     "until a signed clear faults\n",
                     strut, static_cast<unsigned>(t.estop_source));
      }
      return;
    case SafetyState::kBlank:
      if (args.volatile_safety) {
        std::fprintf(log,
                     "strut-fw: strut %d: --volatile-safety: the e-stop latch lives in RAM; a "
                     "restart forgets an e-stop\n",
                     strut);
      }
      return;
    case SafetyState::kStoreUnavailable:
      return;  // said when the store failed to open
    case SafetyState::kRecordMissing:
      if (args.store_dir == nullptr) {
        std::fprintf(log,
                     "strut-fw: strut %d: no --store: an e-stop would not survive a restart, so "
                     "the board stays stopped (give --store DIR, or --volatile-safety on a "
                     "bench)\n",
                     strut);
        return;
      }
      [[fallthrough]];
    case SafetyState::kRecordDamaged:
      std::fprintf(log,
                   "strut-fw: strut %d: %s in the store: the board stays stopped until a signed "
                   "clear faults\n",
                   strut, to_string(t.safety_boot_state));
      return;
  }
}

void trust_robot_key(StrutNode& node, const hal::SignatureVerifier& verifier) {
  node.set_pool_trust(&verifier, policies::kRobotPublicKey);
}

void report_pool(const StrutTelemetry& t, std::FILE* log) {
  if (t.pool_error == PoolError::kOk || t.pool_error == PoolError::kNoActiveSlot ||
      t.pool_error == PoolError::kStoreUnavailable) {
    return;  // nothing stored, or already said when the store failed to open
  }
  std::fprintf(log, "strut-fw: policy store content refused (%s); running the %s pool version %u\n",
               to_string(t.pool_error),
               t.pool_source == PoolSource::kStore ? "previous stored" : "built-in",
               static_cast<unsigned>(t.pool_version));
}

int run_strut_fw(const StrutFwArgs& args, const FirmwareConfig& config) {
  const std::unique_ptr<hal::SocketCanPort> robot_bus = open_bus(args.bus, "");
  if (!robot_bus) return kExitSetup;
  // The strut's own drive bus, with --drives cia402: its four CiA 402 drives.
  const bool use_cia402 = args.drives == DriveBackend::kCia402;
  std::unique_ptr<hal::SocketCanPort> drive_bus;
  if (use_cia402) {
    drive_bus = open_bus(args.drive_bus, "drive bus: ");
    if (!drive_bus) return kExitSetup;
  }
  BoardStore board_store(args.store_dir, args.volatile_safety, stderr);
  if (!install_shutdown_handlers()) {
    std::fprintf(stderr, "strut-fw: cannot install SIGTERM/SIGINT handlers: %s\n",
                 std::strerror(errno));
    return kExitSetup;
  }

  hal::MonotonicClock clock;
  CycleClock cycle_clock;
  cycle_clock.set(clock.now_us());
  BatchedCanPort port(*robot_bus);
  CanMuscleDriveBank drives(args.strut, cycle_clock, config.feedback_timeout_us);
  std::optional<BatchedCanPort> drive_port;
  if (use_cia402) drive_port.emplace(*drive_bus);
  cia402::Cia402DriveBank cia402_drives(cycle_clock, config.drive, config.rest_length,
                                        config.feedback_timeout_us);
  CanEndcapSensorPair endcaps(args.strut, cycle_clock, config.status_timeout_us);
  FrameFanout<2> sink({&drives, &endcaps});
  hal::GetrandomEntropy entropy;
  const StrutHardware hw{port,
                         cycle_clock,
                         use_cia402 ? cia402_drives.drive_pointers() : drives.drive_pointers(),
                         endcaps.sensor_pointers(),
                         board_store.store(),
                         &entropy};
  StrutNode node(args.strut, hw, policies::kBuiltinPool, config);
  node.set_firmware_version(kFirmwareVersionId);  // in its heartbeat, as --version says
  const hal::SodiumSignatureVerifier verifier;
  trust_robot_key(node, verifier);
  // After the node: destroyed first, it waits for a write in flight before the node goes.
  ThreadWorker worker;
  node.set_background_worker(worker);
  node.set_frame_sink(&sink);  // before init(): it also sets the endcap frames' filter
  if (!node.init()) {
    std::fprintf(stderr, "strut-fw: warning: %s refused the CAN filters; running unfiltered\n",
                 args.bus);
  }
  report_pool(node.telemetry(), stderr);
  report_safety(node.telemetry(), args, stderr);

  BoardWatchdog watchdog;
  hal::OpenError watchdog_error;
  if (!watchdog.open(args.watchdog, stderr, watchdog_error)) {
    std::fprintf(stderr, "strut-fw: %s\n", watchdog_error.message());
    return kExitSetup;
  }
  // Last, so that memory locking covers everything set up above.
  const RealtimeOutcome realtime = enter_realtime(args.rt_priority, stderr);
  WatchdogKicker kicker(watchdog.get(), watchdog_kick_interval_us(watchdog.timeout_us()));
  watchdog.ready();

  const std::uint64_t start_us = clock.now_us();
  const bool timed = args.duration_s > 0.0;
  const std::uint64_t end_us = start_us + static_cast<std::uint64_t>(args.duration_s * 1e6);
  CyclePacer pacer(config.cycle_period_us, start_us);
  RunStats stats;
  stats.strut = args.strut;
  ClearFaultsLog clear_log;
  DuplicateIdLog duplicate_log;
  SafetyLog safety_log(args.store_dir != nullptr);
  DriveBusLog drive_log(args.strut, config.drive.fault_reset_attempts, start_us);
  int status = kExitOk;
  while (!shutdown_requested()) {
    const std::uint64_t deadline_us = pacer.next_deadline_us();
    if (timed && deadline_us > end_us) break;
    if (!clock.sleep_until_us(deadline_us)) {
      std::fprintf(stderr, "strut-fw: clock_nanosleep failed: %s\n", std::strerror(errno));
      status = kExitRuntime;
      break;
    }
    if (shutdown_requested()) break;
    const std::uint64_t now_us = clock.now_us();
    kicker.on_cycle_start(now_us, pacer.on_cycle_start(now_us));
    cycle_clock.set(now_us);
    port.begin_cycle();
    if (drive_port) {
      drive_port->begin_cycle();
      hal::CanFrame frame;
      while (drive_port->poll(frame) == hal::CanStatus::kOk) cia402_drives.on_frame(frame);
    }
    node.step();  // drains the bus, hands feedback to the bank, commands it, sends the status
    clear_log.after_step(node, stderr);
    duplicate_log.after_step(node, stderr);
    safety_log.after_step(node, stderr);
    if (drive_port) {
      // In the cycle the e-stop latches, and while the board is boot-held or its store does not
      // hold its safety state yet: quick stop to all four drives, none enabled.
      cia402_drives.step(now_us, node.telemetry().estop_holds, *drive_port);
      drive_port->end_cycle(kSendBudget_us);
      drive_log.after_step(cia402_drives, now_us, stderr);
    } else {
      drives.flush(port);
    }
    port.end_cycle(kSendBudget_us);
    ++stats.cycles;
  }

  const StrutTelemetry& t = node.telemetry();
  stats.missed_deadlines = pacer.missed_deadlines();
  stats.skipped_cycles = pacer.skipped_cycles();
  stats.max_late_us = pacer.max_late_us();
  stats.rx_frames = port.rx_frames();
  stats.rx_rejected =
      t.rx_rejected + drives.stats().rejected_frames + endcaps.stats().rejected_frames;
  stats.tx_frames = port.tx_frames();
  stats.tx_failures = port.tx_failures();
  stats.tx_failed_batches = port.tx_failed_batches();
  stats.status_send_failures = t.tx_failures;
  stats.setpoints_sent = drives.stats().setpoints_sent;
  stats.drive_feedback_frames = drives.stats().rest_length_frames + drives.stats().tension_frames;
  stats.endcap_frames = endcaps.stats().frames;
  note_node_state(node, stats);
  stats.clears_done = clear_log.done();
  stats.exit_signal = shutdown_signal();
  stats.receive = receive_stats(t, port.rx_left_over());
  stats.watchdog = watchdog.kind();
  stats.watchdog_kicks = kicker.kicks();
  stats.watchdog_kick_failures = kicker.failed_kicks();
  stats.watchdog_kicks_withheld = kicker.withheld();
  stats.memory_locked = realtime.memory_locked;
  stats.sched_fifo = realtime.fifo;
  if (use_cia402) {
    stats.drives = "cia402";
    stats.drive_bus = drive_log.stats();
  }
  // Disarmed only on a clean stop: a loop that failed leaves it to the watchdog to restart the
  // board.
  if (status == kExitOk && watchdog.get() != nullptr) watchdog.get()->stop();
  if (!report(args, stats) && status == kExitOk) status = kExitRuntime;
  return status;
}

}  // namespace sb::fw::app
