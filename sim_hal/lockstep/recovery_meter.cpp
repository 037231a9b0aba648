#include "sim_hal/lockstep/recovery_meter.hpp"

namespace sb::sim {

void RecoveryMeter::update(const BoardReports& boards) {
  std::array<bool, fw::kRecoveryKinds> reported{};
  std::array<bool, fw::kRecoveryKinds> gave_up{};
  gave_up_now_ = false;
  for (int b = 0; b < topo::kRods; ++b) {
    const auto i = static_cast<std::size_t>(b);
    const BoardReport& r = boards[i];
    if (!r.alive) {
      last_gave_up_[i] = false;
      continue;
    }
    const auto k = static_cast<std::size_t>(r.recovery);
    if (r.recovery != fw::RecoveryKind::kNone) {
      reported[k] = true;
      last_kind_[i] = r.recovery;
      if (r.recovery_gave_up) gave_up[k] = true;
    } else if (r.recovery_gave_up && !last_gave_up_[i]) {
      gave_up[static_cast<std::size_t>(last_kind_[i])] = true;
    }
    gave_up_now_ = gave_up_now_ || r.recovery_gave_up;
    last_gave_up_[i] = r.recovery_gave_up;
  }
  for (int kind = 1; kind < fw::kRecoveryKinds; ++kind) {
    const auto k = static_cast<std::size_t>(kind);
    RecoveryTally& t = stats_[k];
    if (!open_[k] && reported[k]) {
      open_[k] = true;
      gave_up_in_open_[k] = false;
      ++t.started;
    }
    if (!open_[k]) continue;
    if (gave_up[k] && !gave_up_in_open_[k]) {
      gave_up_in_open_[k] = true;
      ++t.gave_up;
    }
    if (!reported[k]) {
      open_[k] = false;
      if (!gave_up_in_open_[k]) ++t.succeeded;
    }
  }
}

}  // namespace sb::sim
