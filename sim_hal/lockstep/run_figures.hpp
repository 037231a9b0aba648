#pragma once
// The figures that see every stop, and the one rule that names how a run ended, for both loops:
// the lockstep runner's RunSummary and the HIL server's summary carry the same RunFigures, built
// by the same FiguresMeter from the same per-board reports.
#include <string>
#include <string_view>

#include "sim_hal/lockstep/board_report.hpp"
#include "sim_hal/lockstep/recovery_meter.hpp"
#include "sim_hal/lockstep/stop_meter.hpp"

namespace sb::sim {

// A stop longer than this is a failure to roll: the "no stop longer than 5 s".
inline constexpr double kLongestAllowedStop_s = 5.0;

enum class Outcome {
  kAllTargetsReached,
  kStoppedUnknownState,
  kRecoveryGaveUp,
  kStalled,
  kOutOfTime
};

std::string_view outcome_name(Outcome o);  // the JSON value, e.g. "stopped_unknown_state"

struct RunFigures {
  int targets_reached = 0;
  int targets_total = 0;
  StopStats stops;
  RecoveryStats recoveries{};
  bool gave_up_at_end = false;  // some live board reported gave_up in the last cycle
  Outcome outcome = Outcome::kOutOfTime;
  std::string outcome_detail;  // one plain line
};

// The outcome rule, in this order: every target reached; a robot held by a recovery that gave up
// and stopped (no flop, or unknown, for longer than kLongestAllowedStop_s at the end); stopped in
// an unknown state for that long at the end; stalled (no flop for that long at the end); else out
// of time. Fills outcome and outcome_detail from the other fields.
void decide_outcome(RunFigures& f);

class FiguresMeter {
 public:
  // Starts afresh: nothing measured before (the HIL server arms once all boards are up).
  void start(double start_s, const Vec3& com) {
    recoveries_ = RecoveryMeter{};
    stops_.start(start_s, com);
  }
  void update(double t_s, int rest_truth, const Vec3& com, const BoardReports& boards) {
    stops_.update(t_s, rest_truth, com, boards);
    recoveries_.update(boards);
  }
  RunFigures figures(int targets_reached, int targets_total) const;

 private:
  StopMeter stops_;
  RecoveryMeter recoveries_;
};

}  // namespace sb::sim
