#include "firmware/app/run_stats.hpp"

#include <cinttypes>
#include <cstring>

namespace sb::fw::app {

bool write_stats_json(std::FILE* out, const RunStats& s) {
  const int n = std::fprintf(
      out,
      "{\"strut\": %d, \"cycles\": %" PRIu64 ", \"missed_deadlines\": %" PRIu64
      ", \"skipped_cycles\": %" PRIu64 ", \"max_late_us\": %" PRIu64 ", \"rx_frames\": %" PRIu64
      ", \"rx_rejected\": %" PRIu64 ", \"tx_frames\": %" PRIu64 ", \"tx_failures\": %" PRIu64
      ", \"tx_failed_batches\": %" PRIu64 ", \"status_send_failures\": %" PRIu64
      ", \"setpoints_sent\": %" PRIu64 ", \"drive_feedback_frames\": %" PRIu64
      ", \"endcap_frames\": %" PRIu64
      ", \"fault_word\": %u, \"fault_history\": %u, \"estop_latched\": %s"
      ", \"estop_boot_held\": %s, \"estop_source\": %u, \"clears_done\": %" PRIu64
      ", \"clears_refused_estop\": %" PRIu64
      ", \"safety_boot_state\": \"%s\""
      ", \"safety_write_failed\": %s, \"estop_unreadable\": %" PRIu64
      ", \"clears_overtaken\": %" PRIu64 ", \"pool_version\": %" PRIu32 ", \"pool_crc32\": %" PRIu32
      ", \"pool_source\": \"%s\", \"watchdog\": \"%s\""
      ", \"watchdog_kicks\": %" PRIu64 ", \"watchdog_kick_failures\": %" PRIu64
      ", \"watchdog_kicks_withheld\": %" PRIu64
      ", \"memory_locked\": %s, \"sched_fifo\": %s, \"exit_signal\": %d, \"drives\": \"%s\"",
      s.strut, s.cycles, s.missed_deadlines, s.skipped_cycles, s.max_late_us, s.rx_frames,
      s.rx_rejected, s.tx_frames, s.tx_failures, s.tx_failed_batches, s.status_send_failures,
      s.setpoints_sent, s.drive_feedback_frames, s.endcap_frames, s.fault_word, s.fault_history,
      s.estop_latched ? "true" : "false", s.estop_boot_held ? "true" : "false", s.estop_source,
      s.clears_done, s.clears_refused_estop, s.safety_boot_state,
      s.safety_write_failed ? "true" : "false", s.estop_unreadable, s.clears_overtaken,
      s.pool_version, s.pool_crc32, s.pool_source, s.watchdog, s.watchdog_kicks,
      s.watchdog_kick_failures, s.watchdog_kicks_withheld, s.memory_locked ? "true" : "false",
      s.sched_fifo ? "true" : "false", s.exit_signal, s.drives);
  if (n <= 0) return false;
  const ReceiveStats& r = s.receive;
  const int m = std::fprintf(
      out,
      ", \"rx_left_over\": %" PRIu64 ", \"rx_bound_cycles\": %" PRIu64
      ", \"rx_out_of_range\": %" PRIu64 ", \"status_sequence_jumps\": %" PRIu64
      ", \"status_sequence_repeats\": %" PRIu64 ", \"status_sequence_behind\": %" PRIu64
      ", \"goal_sequence_jumps\": %" PRIu64 ", \"goal_sequence_repeats\": %" PRIu64
      ", \"goal_sequence_behind\": %" PRIu64 ", \"goal_rate_refused\": %" PRIu64
      ", \"estop_sequence_jumps\": %" PRIu64 ", \"estop_sequence_repeats\": %" PRIu64
      ", \"command_rate_refused\": %" PRIu64 ", \"pool_query_rate_refused\": %" PRIu64
      ", \"duplicate_id_frames\": %" PRIu64 ", \"duplicate_id\": %s",
      r.rx_left_over, r.rx_bound_cycles, r.rx_out_of_range, r.status_sequence_jumps,
      r.status_sequence_repeats, r.status_sequence_behind, r.goal_sequence_jumps,
      r.goal_sequence_repeats, r.goal_sequence_behind, r.goal_rate_refused, r.estop_sequence_jumps,
      r.estop_sequence_repeats, r.command_rate_refused, r.pool_query_rate_refused,
      r.duplicate_id_frames, r.duplicate_id ? "true" : "false");
  if (m <= 0) return false;
  if (std::strcmp(s.drives, "cia402") == 0 && !write_drive_bus_json(out, s.drive_bus)) return false;
  return std::fprintf(out, "}\n") > 0 && std::fflush(out) == 0;
}

}  // namespace sb::fw::app
