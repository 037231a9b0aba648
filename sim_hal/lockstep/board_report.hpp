#pragma once
// What the figures take from one board in one cycle, the same in both loops: the lockstep runner
// fills it from the board's telemetry, the HIL server from the board's last status frame (the
// telemetry's fields are the status frame's, so the two are one definition).
#include <array>

#include "firmware/control/recovery_kind.hpp"
#include "firmware/topology/geometry.hpp"

namespace sb::sim {

struct BoardReport {
  bool alive = false;
  int face = -1;  // AgreementMeter::face_or_unknown of the reported face
  fw::RecoveryKind recovery = fw::RecoveryKind::kNone;
  bool recovery_gave_up = false;
};

using BoardReports = std::array<BoardReport, topo::kRods>;

// A reported recovery signal as the meters take it: a value outside the enum is none.
constexpr fw::RecoveryKind recovery_or_none(int value) {
  return value > 0 && value < fw::kRecoveryKinds ? static_cast<fw::RecoveryKind>(value)
                                                 : fw::RecoveryKind::kNone;
}

}  // namespace sb::sim
