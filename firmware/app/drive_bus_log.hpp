#pragma once
// strut-fw's account of its CiA 402 drives: one stderr line for each event that matters to whoever
// reads a board's log (the drives enabled, a fault and its error code, a fault reset, an EMCY, a
// heartbeat lost or back, a bring-up that failed and why), and the figures for its final
// statistics. It compares the bank's status cycle to cycle, so it costs the loop a few compares.
#include <array>
#include <cstdint>
#include <cstdio>

#include "firmware/drives/cia402/cia402_drive_bank.hpp"

namespace sb::fw::app {

struct DriveBusStats {
  cia402::Cia402BankStatus bank{};     // after the last step: at the end of the run
  char failure[160] = {};              // describe() of a failed bank
  std::uint32_t enabled_after_ms = 0;  // from the first cycle to all four enabled; 0: never
  std::uint32_t heartbeat_losses = 0;  // times a drive's heartbeat was lost
  std::uint32_t pdo_losses = 0;        // times a drive's TPDO went missing
};

class DriveBusLog {
 public:
  DriveBusLog(int strut, int fault_reset_attempts, std::uint64_t start_us)
      : strut_(strut), fault_reset_attempts_(fault_reset_attempts), start_us_(start_us) {}
  void after_step(const cia402::Cia402DriveBank& bank, std::uint64_t now_us, std::FILE* log);
  const DriveBusStats& stats() const { return stats_; }

 private:
  int strut_;
  int fault_reset_attempts_;
  std::uint64_t start_us_;
  bool said_failed_ = false;
  DriveBusStats stats_{};  // its bank: last cycle's status, what this cycle's is compared with
};

// The drives' part of the stats JSON: `, "drive_bus": {...}` (nothing for the virtual drives).
bool write_drive_bus_json(std::FILE* out, const DriveBusStats& s);

}  // namespace sb::fw::app
