#pragma once
// The figures that see every stop (sim_hal/lockstep/run_figures.hpp) under the same JSON keys in
// every summary that has them: run, hil serve / hil run (and so the demo), training validation
// and the sweeps. Header-only, for nlohmann::json and ordered_json alike (training writes
// ordered_json).
#include <string>

#include "firmware/control/recovery_kind.hpp"
#include "sim_hal/lockstep/run_figures.hpp"

namespace sb::cli {

// {"faceless_rest": {"started", "succeeded", "gave_up"}, "two_face_rest": ..., ...}
template <class Json>
Json recoveries_json(const sim::RecoveryStats& r) {
  Json out = Json::object();
  for (int k = 1; k < fw::kRecoveryKinds; ++k) {
    const sim::RecoveryTally& t = r[static_cast<std::size_t>(k)];
    out[std::string(fw::recovery_name(static_cast<fw::RecoveryKind>(k)))] = {
        {"started", t.started}, {"succeeded", t.succeeded}, {"gave_up", t.gave_up}};
  }
  return out;
}

// Adds the figures to `out`, an object.
template <class Json>
void add_figures(const sim::RunFigures& f, Json& out) {
  out["targets_reached"] = f.targets_reached;
  out["targets_total"] = f.targets_total;
  out["unknown_state_s"] = f.stops.unknown_state_s;
  out["longest_without_state_change_s"] = f.stops.longest_without_state_change_s;
  out["long_stop_bound_s"] = sim::kLongestAllowedStop_s;  // a longer stop is a failure to roll
  out["longest_still_s"] = f.stops.longest_still_s;
  out["recoveries"] = recoveries_json<Json>(f.recoveries);
  out["outcome"] = std::string(sim::outcome_name(f.outcome));
  out["outcome_detail"] = f.outcome_detail;
}

}  // namespace sb::cli
