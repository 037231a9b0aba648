#pragma once
// Robot-wide recovery episodes, counted from what the live boards report, shared by the lockstep
// runner and the HIL server. The six boards decide on the same shared word, so they normally
// enter and leave a recovery in the same cycle; counting per board would count each recovery six
// times, and a board that lags by a lost frame would split one into two. So an episode of kind k
// starts when some live board reports k while none did, and ends when no live board reports k.
// It gave up when any board reported gave_up for k during it (counted at once, because a board
// that gave up holds and may keep reporting it to the end of the run); it succeeded when it ended
// with no such report. An episode still open at the end is neither: started - succeeded - gave_up.
#include <array>

#include "sim_hal/lockstep/board_report.hpp"

namespace sb::sim {

struct RecoveryTally {
  int started = 0;
  int succeeded = 0;
  int gave_up = 0;
};

// Indexed by fw::RecoveryKind; kNone stays zero.
using RecoveryStats = std::array<RecoveryTally, fw::kRecoveryKinds>;

class RecoveryMeter {
 public:
  void update(const BoardReports& boards);
  const RecoveryStats& stats() const { return stats_; }
  // Some live board reported gave_up in the last update: the robot is holding after giving up.
  bool gave_up_now() const { return gave_up_now_; }

 private:
  RecoveryStats stats_{};
  std::array<bool, fw::kRecoveryKinds> open_{};
  std::array<bool, fw::kRecoveryKinds> gave_up_in_open_{};
  // Per board: the last kind it reported other than none, and its gave_up flag last cycle, so a
  // board that drops back to none as it gives up is still charged to the kind it was in.
  std::array<fw::RecoveryKind, topo::kRods> last_kind_{};
  std::array<bool, topo::kRods> last_gave_up_{};
  bool gave_up_now_ = false;
};

}  // namespace sb::sim
