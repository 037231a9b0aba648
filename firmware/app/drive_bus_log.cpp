#include "firmware/app/drive_bus_log.hpp"

#include <cinttypes>
#include <cstring>

namespace sb::fw::app {
namespace {

using cia402::Cia402DriveStatus;

const char* mode_name(cia402::Mode m) {
  return m == cia402::Mode::kCyclicSyncPosition ? "csp" : "pp";
}

}  // namespace

void DriveBusLog::after_step(const cia402::Cia402DriveBank& bank, std::uint64_t now_us,
                             std::FILE* log) {
  const cia402::Cia402BankStatus& st = bank.status();
  for (int k = 0; k < cia402::kDrivesPerBus; ++k) {
    const Cia402DriveStatus& now = st.drives[static_cast<std::size_t>(k)];
    const Cia402DriveStatus& was = stats_.bank.drives[static_cast<std::size_t>(k)];
    const int node = cia402::drive_node_id(k);
    if (now.faults > was.faults) {
      std::fprintf(log, "strut-fw: strut %d: drive node %d in fault (statusword 0x%04x)\n", strut_,
                   node, static_cast<unsigned>(now.statusword));
    }
    if (now.error_code != was.error_code && now.error_code != 0) {
      std::fprintf(log, "strut-fw: strut %d: drive node %d error code 0x%04x (0x603F)\n", strut_,
                   node, static_cast<unsigned>(now.error_code));
    }
    if (now.fault_resets > was.fault_resets) {
      std::fprintf(log, "strut-fw: strut %d: drive node %d fault reset %d of %d\n", strut_, node,
                   now.fault_resets, fault_reset_attempts_);
    }
    if (now.fault_resets_exhausted && !was.fault_resets_exhausted) {
      std::fprintf(log, "strut-fw: strut %d: drive node %d stays in fault: fault resets used up\n",
                   strut_, node);
    }
    if (now.emcy_count > was.emcy_count) {
      std::fprintf(log, "strut-fw: strut %d: drive node %d EMCY 0x%04x\n", strut_, node,
                   static_cast<unsigned>(now.last_emcy_code));
    }
    if (now.heartbeat_lost != was.heartbeat_lost) {
      if (now.heartbeat_lost) ++stats_.heartbeat_losses;
      std::fprintf(log, "strut-fw: strut %d: drive node %d heartbeat %s\n", strut_, node,
                   now.heartbeat_lost ? "lost" : "back");
    }
    if (now.pdo_missing && !was.pdo_missing) {
      ++stats_.pdo_losses;
      std::fprintf(log, "strut-fw: strut %d: drive node %d TPDO missing\n", strut_, node);
    }
  }
  if (st.operational != stats_.bank.operational) {
    if (st.operational && stats_.enabled_after_ms == 0) {
      stats_.enabled_after_ms = static_cast<std::uint32_t>((now_us - start_us_) / 1000u);
    }
    std::fprintf(log, "strut-fw: strut %d: CiA 402 drives %s (%s)\n", strut_,
                 st.operational ? "all four operation enabled" : "not all enabled: holding",
                 mode_name(st.drives[0].mode));
  }
  // Once per run of failures (the bank retries with a back-off; each retry is not news), and
  // once when the failed drives are up again.
  if (st.failed && !said_failed_) {
    said_failed_ = true;
    bank.describe(stats_.failure, sizeof stats_.failure);
    std::fprintf(log,
                 "strut-fw: strut %d: drive bus bring-up failed: %s; the board holds and tries "
                 "again\n",
                 strut_, stats_.failure);
  } else if (!st.failed && said_failed_) {
    said_failed_ = false;
    std::fprintf(log, "strut-fw: strut %d: drive bus bring-up no longer failing\n", strut_);
  }
  stats_.bank = st;
}

bool write_drive_bus_json(std::FILE* out, const DriveBusStats& s) {
  const cia402::Cia402BankStatus& b = s.bank;
  int n = std::fprintf(
      out,
      ", \"drive_bus\": {\"operational\": %s, \"failed\": %s, \"failure\": \"%s\""
      ", \"enabled_after_ms\": %" PRIu32 ", \"sdo_aborts\": %" PRIu32 ", \"sdo_timeouts\": %" PRIu32
      ", \"emcy_frames\": %" PRIu32 ", \"sync_sent\": %" PRIu32 ", \"rpdo_sent\": %" PRIu32
      ", \"tpdo_received\": %" PRIu32 ", \"send_failures\": %" PRIu32
      ", \"heartbeat_losses\": %" PRIu32 ", \"pdo_losses\": %" PRIu32
      ", \"heartbeats_sent\": %" PRIu32 ", \"quick_stops_by_sdo\": %" PRIu32 ", \"drives\": [",
      b.operational ? "true" : "false", b.failed ? "true" : "false", s.failure, s.enabled_after_ms,
      b.sdo_aborts, b.sdo_timeouts, b.emcy_frames, b.sync_sent, b.rpdo_sent, b.tpdo_received,
      b.send_failures, s.heartbeat_losses, s.pdo_losses, b.heartbeats_sent, b.quick_stops_by_sdo);
  for (int k = 0; k < cia402::kDrivesPerBus && n > 0; ++k) {
    const Cia402DriveStatus& d = b.drives[static_cast<std::size_t>(k)];
    n = std::fprintf(out,
                     "%s{\"node\": %d, \"state\": \"%s\", \"mode\": \"%s\", \"error_code\": %u"
                     ", \"faults\": %" PRIu32 ", \"fault_resets\": %d, \"emcy_count\": %" PRIu32
                     ", \"last_emcy_code\": %u, \"heartbeat_lost\": %s, \"feedback_valid\": %s"
                     ", \"bringup_attempts\": %d, \"bringup_failed\": %s}",
                     k == 0 ? "" : ", ", cia402::drive_node_id(k), cia402::to_string(d.state),
                     mode_name(d.mode), static_cast<unsigned>(d.error_code), d.faults,
                     d.fault_resets, d.emcy_count, static_cast<unsigned>(d.last_emcy_code),
                     d.heartbeat_lost ? "true" : "false", d.feedback_valid ? "true" : "false",
                     d.bringup_attempts, d.bringup_failed ? "true" : "false");
  }
  return n > 0 && std::fprintf(out, "]}") > 0;
}

}  // namespace sb::fw::app
