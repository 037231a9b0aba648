#include "sim_hal/lockstep/run_figures.hpp"

#include <cstdio>

namespace sb::sim {

std::string_view outcome_name(Outcome o) {
  switch (o) {
    case Outcome::kAllTargetsReached:
      return "all_targets_reached";
    case Outcome::kStoppedUnknownState:
      return "stopped_unknown_state";
    case Outcome::kRecoveryGaveUp:
      return "recovery_gave_up";
    case Outcome::kStalled:
      return "stalled";
    case Outcome::kOutOfTime:
      return "out_of_time";
  }
  return "?";
}

namespace {

std::string gave_up_kinds(const RecoveryStats& r) {
  std::string out;
  for (int k = 1; k < fw::kRecoveryKinds; ++k) {
    if (r[static_cast<std::size_t>(k)].gave_up == 0) continue;
    if (!out.empty()) out += ", ";
    out += recovery_name(static_cast<fw::RecoveryKind>(k));
  }
  return out.empty() ? "a" : out;
}

}  // namespace

void decide_outcome(RunFigures& f) {
  const StopStats& s = f.stops;
  char line[200];
  const int n = std::snprintf(line, sizeof line, "reached %d of %d targets", f.targets_reached,
                              f.targets_total);
  std::string detail(line, static_cast<std::size_t>(n));
  const bool stopped_unknown = s.unknown_at_end_s > kLongestAllowedStop_s;
  const bool stopped = s.without_state_change_at_end_s > kLongestAllowedStop_s;
  if (f.targets_reached >= f.targets_total) {
    f.outcome = Outcome::kAllTargetsReached;
  } else if (f.gave_up_at_end && (stopped || stopped_unknown)) {
    f.outcome = Outcome::kRecoveryGaveUp;
    std::snprintf(line, sizeof line, ": %s recovery gave up and the robot held for the last %.1f s",
                  gave_up_kinds(f.recoveries).c_str(), s.without_state_change_at_end_s);
    detail += line;
  } else if (stopped_unknown) {
    f.outcome = Outcome::kStoppedUnknownState;
    std::snprintf(line, sizeof line, ": stopped in an unknown state for the last %.1f s",
                  s.unknown_at_end_s);
    detail += line;
  } else if (stopped) {
    f.outcome = Outcome::kStalled;
    std::snprintf(line, sizeof line, ": stalled, no flop in the last %.1f s",
                  s.without_state_change_at_end_s);
    detail += line;
  } else {
    f.outcome = Outcome::kOutOfTime;
    if (s.longest_without_state_change_s > kLongestAllowedStop_s) {
      std::snprintf(line, sizeof line, ": out of time (it rolled on after a stop of %.1f s)",
                    s.longest_without_state_change_s);
    } else {
      std::snprintf(line, sizeof line, ": out of time (no stop longer than %.0f s)",
                    kLongestAllowedStop_s);
    }
    detail += line;
  }
  f.outcome_detail = detail;
}

RunFigures FiguresMeter::figures(int targets_reached, int targets_total) const {
  RunFigures f;
  f.targets_reached = targets_reached;
  f.targets_total = targets_total;
  f.stops = stops_.stats();
  f.recoveries = recoveries_.stats();
  f.gave_up_at_end = recoveries_.gave_up_now();
  decide_outcome(f);
  return f;
}

}  // namespace sb::sim
