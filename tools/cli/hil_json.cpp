#include "tools/cli/hil_json.hpp"

#include <algorithm>

#include "sim_hal/bus/frame_bits.hpp"
#include "tools/cli/run_summary_json.hpp"

namespace sb::cli {

nlohmann::json to_json(const sim::hil::ServerSummary& s) {
  nlohmann::json struts = nlohmann::json::array();
  for (int i = 0; i < static_cast<int>(s.struts.size()); ++i) {
    const sim::hil::StrutRecord& r = s.struts[static_cast<std::size_t>(i)];
    struts.push_back({
        {"strut", i},
        {"heard", r.heard},
        {"status_frames", r.frames},
        {"status_out_of_sequence", r.rejected_sequence},
        {"stale_reports", r.stale_reports},
        {"fault_history", r.fault_history},
        {"fault_word", r.last.fault_word},
        {"face", r.last.face},
        {"flop_state", r.last.flop_state},
        {"pool_version", r.last.pool_version},
        {"pool_crc8", r.last.pool_crc8},
        {"went_missing", r.went_missing},
        {"rejoined", r.rejoined},
    });
  }
  nlohmann::json events = nlohmann::json::array();
  for (const sim::hil::AliveEvent& e : s.alive_events) {
    events.push_back({{"t_s", e.time_s}, {"strut", e.strut}, {"alive", e.alive}});
  }
  const sim::hil::ServerCounters& c = s.counters;
  nlohmann::json j = {
      {"armed", s.armed},
      {"all_alive_at_arm", s.all_alive_at_arm},
      {"wait_for_boards_s", s.wait_for_boards_s},
      {"duration_s", s.run_time_s},
      {"sim_time_s", s.sim_time_s},
      {"cycles", s.cycles},
      {"run_cycles", s.run_cycles},
      {"missed_deadlines", s.deadlines.missed_deadlines},
      {"skipped_cycles", s.deadlines.skipped_cycles},
      {"max_late_us", s.deadlines.max_late_us},
      {"progress_toward_goal_m", s.progress_toward_goal_m},
      {"displacement_m", s.displacement_m},
      {"distance_to_target_m", s.distance_to_target_m},
      {"flops", s.flops},
      {"rod_contacts", s.rods.contacts},
      {"min_rod_clearance_m", s.rods.min_clearance_m},
      {"final_position_m", {s.final_com.x, s.final_com.y}},
      {"state_agreement", s.agreement.agreement()},
      {"state_agreement_at_rest", s.agreement_at_rest.agreement()},
      {"agreement_at_rest",
       {{"counted_cycles", s.agreement_at_rest.counted_cycles},
        {"agreed_cycles", s.agreement_at_rest.agreed_cycles},
        {"wrong_face_cycles", s.agreement_at_rest.wrong_cycles},
        {"unknown_face_cycles", s.agreement_at_rest.unknown_cycles},
        {"faceless_rest_cycles", s.agreement_at_rest.faceless_rest_cycles},
        {"longest_wrong_face_cycles", s.agreement_at_rest.longest_wrong_run}}},
      {"agreement",
       {{"counted_cycles", s.agreement.counted_cycles},
        {"agreed_cycles", s.agreement.agreed_cycles},
        {"wrong_face_cycles", s.agreement.wrong_cycles},
        {"unknown_face_cycles", s.agreement.unknown_cycles},
        {"faceless_rest_cycles", s.agreement.faceless_rest_cycles},
        {"longest_wrong_face_cycles", s.agreement.longest_wrong_run}}},
      {"frames",
       {{"sent", c.frames_sent},
        {"dropped_by_fault_injection", c.frames_dropped},
        {"send_failures", c.send_failures},
        {"received", c.frames_received},
        {"setpoints_applied", c.setpoints_applied},
        {"status_taken", c.status_taken},
        {"status_not_taken", c.status_not_taken},
        {"malformed", c.malformed}}},
      {"bits_sent", c.bits_sent},
      {"bits_received", c.bits_received},
      {"bus_load_seen", s.bus_load_seen},
      {"struts_alive", s.alive},
      {"struts_alive_min", s.alive_min},
      {"alive_events", events},
      {"struts", struts},
  };
  if (s.cia402) {
    // Each drive bus's load over the whole run (bring-up included), at the robot bus's bitrate.
    nlohmann::json buses = nlohmann::json::array();
    for (const sim::hil::DriveBusCounters& d : s.drive_buses) {
      buses.push_back({{"frames_received", d.frames_received},
                       {"frames_sent", d.frames_sent},
                       {"send_failures", d.send_failures},
                       {"bits", d.bits},
                       {"load", s.wall_time_s > 0 ? static_cast<double>(d.bits) /
                                                        (sim::kCanBitrate_bps * s.wall_time_s)
                                                  : 0.0}});
    }
    j["drives"] = "cia402";
    j["drive_buses"] = buses;
    nlohmann::json latency = nlohmann::json::array();
    nlohmann::json states = nlohmann::json::array();
    nlohmann::json syncs = nlohmann::json::array();
    int max_syncs = 0;
    double max_ms = -1.0;
    bool all = true;
    for (std::size_t d = 0; d < s.quick_stop_latency_ms.size(); ++d) {
      latency.push_back(s.quick_stop_latency_ms[d]);
      states.push_back(s.drive_states[d] != nullptr ? s.drive_states[d] : "");
      all = all && s.quick_stop_latency_ms[d] >= 0;
      max_ms = std::max(max_ms, s.quick_stop_latency_ms[d]);
      syncs.push_back(s.syncs_before_quick_stop[d]);
      max_syncs = std::max(max_syncs, s.syncs_before_quick_stop[d]);
    }
    j["quick_stop"] = {{"estop_heard", s.estop_heard}, {"all_drives", s.estop_heard && all},
                       {"max_latency_ms", max_ms},     {"max_cycles_between", max_syncs},
                       {"cycles_between", syncs},      {"latency_ms", latency}};
    j["drive_states"] = states;
  } else {
    j["drives"] = "virtual";
  }
  add_figures(s.figures, j);
  return j;
}

}  // namespace sb::cli
