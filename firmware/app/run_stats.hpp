#pragma once
// What strut-fw reports when it stops: one JSON object, so a HIL test can read it.
#include <cstdint>
#include <cstdio>

#include "firmware/app/drive_bus_log.hpp"

namespace sb::fw::app {

// The receive discipline's counts (StrutTelemetry, rx_checks.hpp), at the end of the run.
struct ReceiveStats {
  std::uint64_t rx_left_over = 0;     // frames a step left queued for the next cycle
  std::uint64_t rx_bound_cycles = 0;  // cycles that stopped draining at the bound
  std::uint64_t rx_out_of_range = 0;
  std::uint64_t status_sequence_jumps = 0;
  std::uint64_t status_sequence_repeats = 0;
  std::uint64_t status_sequence_behind = 0;
  std::uint64_t goal_sequence_jumps = 0;
  std::uint64_t goal_sequence_repeats = 0;
  std::uint64_t goal_sequence_behind = 0;
  std::uint64_t goal_rate_refused = 0;
  std::uint64_t estop_sequence_jumps = 0;
  std::uint64_t estop_sequence_repeats = 0;
  std::uint64_t command_rate_refused = 0;
  std::uint64_t pool_query_rate_refused = 0;
  std::uint64_t duplicate_id_frames = 0;
  bool duplicate_id = false;  // at the end of the run
};

struct RunStats {
  int strut = 0;
  std::uint64_t cycles = 0;
  std::uint64_t missed_deadlines = 0;  // cycles that started more than one period late
  std::uint64_t skipped_cycles = 0;    // periods dropped to catch up after those
  std::uint64_t max_late_us = 0;
  std::uint64_t rx_frames = 0;
  std::uint64_t rx_rejected = 0;
  std::uint64_t tx_frames = 0;
  std::uint64_t tx_failures = 0;           // frames never sent (full ring, failed batches)
  std::uint64_t tx_failed_batches = 0;     // cycles whose frames did not all go out
  std::uint64_t status_send_failures = 0;  // status frames the node knows were not sent
  std::uint64_t setpoints_sent = 0;
  std::uint64_t drive_feedback_frames = 0;
  std::uint64_t endcap_frames = 0;
  unsigned fault_word = 0;
  unsigned fault_history = 0;
  bool estop_latched = false;              // at the end of the run
  bool estop_boot_held = false;            // at the end of the run (estop_latch.hpp)
  unsigned estop_source = 0xFF;            // who stopped it, as in the heartbeat
  std::uint64_t clears_done = 0;           // clear faults carried out
  std::uint64_t clears_refused_estop = 0;  // clear faults refused while a source asserted
  const char* safety_boot_state = "";      // the store's safety record at start (safety_record)
  bool safety_write_failed = false;        // the last write of that record failed
  std::uint64_t estop_unreadable = 0;      // e-stop-class frames that could not be read
  std::uint64_t clears_overtaken = 0;      // clears an e-stop frame came during: still latched
  std::uint32_t pool_version = 0;
  std::uint32_t pool_crc32 = 0;
  const char* pool_source = "";
  const char* watchdog = "none";  // which watchdog was kicked (board_watchdog.hpp)
  std::uint64_t watchdog_kicks = 0;
  std::uint64_t watchdog_kick_failures = 0;
  std::uint64_t watchdog_kicks_withheld = 0;  // cycles after a late one: no kick
  bool memory_locked = false;                 // --rt-priority: mlockall took
  bool sched_fifo = false;                    // --rt-priority: SCHED_FIFO took
  int exit_signal = 0;  // the signal that stopped the run, 0 when it ran out its duration
  const char* drives = "virtual";  // --drives
  DriveBusStats drive_bus{};       // with --drives cia402
  ReceiveStats receive{};
};

// Returns false when writing failed.
bool write_stats_json(std::FILE* out, const RunStats& s);

}  // namespace sb::fw::app
