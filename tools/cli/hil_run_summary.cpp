#include "tools/cli/hil_run_summary.hpp"

#include <sys/resource.h>

#include <algorithm>
#include <cstdio>
#include <fstream>

#include "firmware/protocol/bus_load.hpp"
#include "firmware/protocol/message_table.hpp"
#include "policies/generated_pool.hpp"
#include "tools/cli/hil_children.hpp"
#include "tools/cli/hil_json.hpp"
#include "tools/cli/run_summary_json.hpp"

namespace sb::cli {
namespace {

using nlohmann::json;

json read_json_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) return nullptr;
  try {
    return json::parse(in);
  } catch (const json::exception&) {
    return nullptr;
  }
}

}  // namespace

json hil_run_summary(const HilRunRecord& r, json& pool, std::vector<std::string>& errors) {
  const sim::hil::ServerSummary& s = *r.server;
  json server = to_json(s);

  // Deadlines: the server's and every board process's own count (strut-fw --stats-json).
  std::uint64_t missed = s.deadlines.missed_deadlines;
  std::uint64_t cycles = s.cycles;
  json processes = json::array();
  json strut_missed = json::array();
  json emulated = json::array();  // the boards that ran a board image under qemu-user
  for (int i = 0; i < topo::kRods; ++i) {
    std::uint64_t m = 0;
    json runs = json::array();
    for (const BoardRun& b : (*r.boards)[static_cast<std::size_t>(i)].runs) {
      json stats = read_json_file(b.stats_path);
      if (stats.is_object()) {
        m += stats.value("missed_deadlines", std::uint64_t{0});
        cycles += stats.value("cycles", std::uint64_t{0});
      } else if (!b.killed_by_us) {
        errors.push_back("strut-fw " + std::to_string(i) + " wrote no statistics to " +
                         b.stats_path);
      }
      runs.push_back({{"pid", b.pid}, {"end", b.end}, {"cpu_s", b.cpu_s}, {"stats", stats}});
    }
    missed += m;
    strut_missed.push_back(m);
    const std::string& image = r.images[static_cast<std::size_t>(i)];
    processes.push_back(
        {{"strut", i}, {"image", image.empty() ? "native" : image}, {"runs", runs}});
    if (!image.empty())
      emulated.push_back({{"strut", i}, {"arch", image}, {"missed_deadlines", m}});
  }

  // Whole-bus figures from the monitor, over the armed part of the run.
  const MonitorCounts& mc = *r.bus_counts;
  const double armed_s = r.arm_us > 0 ? static_cast<double>(r.end_us - r.arm_us) * 1e-6 : 0.0;
  const double bus_load = armed_s > 0 ? static_cast<double>(mc.bits - r.bits_at_arm) /
                                            (fw::proto::kBitrate_bps * armed_s)
                                      : 0.0;
  json by_message = json::object();
  for (const fw::proto::MessageDesc& m : fw::proto::kMessages) {
    by_message[m.name] = mc.by_message[static_cast<std::size_t>(m.key)];
  }

  // Which pool the boards really ran, from their status frames.
  const auto builtin_crc8 = static_cast<std::uint8_t>(policies::kBuiltinPool.crc32 & 0xFFu);
  json crc8 = json::array();
  bool boards_run_builtin = true;
  for (const sim::hil::StrutRecord& st : s.struts) {
    crc8.push_back(st.last.pool_crc8);
    if (st.heard && st.last.pool_crc8 != builtin_crc8) boards_run_builtin = false;
  }
  pool["boards_pool_crc8"] = crc8;
  pool["boards_run_builtin"] = boards_run_builtin;
  if (!boards_run_builtin) {
    std::fprintf(stderr,
                 "superball hil run: warning: the boards report a pool (crc8 %02x) that is not "
                 "superball's built-in pool (crc8 %02x): strut-fw was built with another pool, so "
                 "progress is not comparable with `superball run`\n",
                 static_cast<unsigned>(s.struts[0].last.pool_crc8),
                 static_cast<unsigned>(builtin_crc8));
  }

  // Where the one CPU of the sandbox went: the boards' processes, the server thread, the rest of
  // this process (monitor, storm, live line).
  rusage self{};
  getrusage(RUSAGE_SELF, &self);
  json cpu = {{"server_thread_s", r.server_cpu_s}, {"superball_process_s", cpu_seconds(self)}};
  json strut_cpu = json::array();
  for (const Board& b : *r.boards) {
    double c = 0.0;
    for (const BoardRun& br : b.runs) c += std::max(0.0, br.cpu_s);
    strut_cpu.push_back(c);
  }
  cpu["struts_s"] = strut_cpu;

  json out = {
      {"bus", r.bus},
      {"cpu", cpu},
      {"seed", r.seed},
      {"duration_s", s.run_time_s},
      {"progress_toward_goal_m", s.progress_toward_goal_m},
      {"displacement_m", s.displacement_m},
      {"distance_to_target_m", s.distance_to_target_m},
      {"final_position_m", server["final_position_m"]},
      {"flops", s.flops},
      {"state_agreement", s.agreement.agreement()},
      {"agreement", server["agreement"]},
      {"state_agreement_at_rest", server["state_agreement_at_rest"]},
      {"agreement_at_rest", server["agreement_at_rest"]},
      {"struts_alive", s.alive},
      {"struts_alive_min", s.alive_min},
      {"all_alive_at_start", s.all_alive_at_arm},
      {"alive_events", server["alive_events"]},
      {"missed_deadlines",
       {{"server", s.deadlines.missed_deadlines},
        {"struts", strut_missed},
        {"total", missed},
        {"cycles", cycles},
        {"fraction",
         cycles > 0 ? static_cast<double>(missed) / static_cast<double>(cycles) : 0.0}}},
      {"frames",
       {{"total", mc.frames},
        {"by_message", by_message},
        {"not_in_table", mc.not_in_table},
        {"monitor_overruns", mc.overruns},
        {"storm_sent", r.storm_sent},
        {"server", server["frames"]}}},
      {"bus_load", bus_load},
      {"drives", server["drives"]},
      {"bus_bits", mc.bits - r.bits_at_arm},
      {"pool", pool},
      {"processes", processes},
      {"emulated_boards", emulated},
      {"server", server},
      {"log_dir", r.log_dir},
      {"errors", errors},
  };
  add_figures(s.figures, out);
  return out;
}

}  // namespace sb::cli
