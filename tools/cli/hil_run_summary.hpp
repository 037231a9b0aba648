#pragma once
// The JSON summary of `hil run`: the server's figures, every board process's own statistics, the
// whole-bus figures of the monitor, the pool the boards really ran and where the CPU went.
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "sim_hal/hil/robot_server.hpp"
#include "tools/cli/board_emulation.hpp"
#include "tools/cli/hil_monitor.hpp"
#include "tools/cli/hil_run_boards.hpp"

namespace sb::cli {

struct HilRunRecord {
  std::string bus;
  std::uint64_t seed = 0;
  BoardImages images{};  // which boards ran emulated
  const sim::hil::ServerSummary* server = nullptr;
  const Boards* boards = nullptr;
  const MonitorCounts* bus_counts = nullptr;
  std::uint64_t bits_at_arm = 0;
  std::uint64_t arm_us = 0;  // 0: never armed
  std::uint64_t end_us = 0;
  double server_cpu_s = -1.0;
  std::uint64_t storm_sent = 0;
  std::string log_dir;  // empty: nothing kept
};

// `pool` gains what the boards reported; `errors` gains a board that wrote no statistics, and is
// then written into the summary.
nlohmann::json hil_run_summary(const HilRunRecord& r, nlohmann::json& pool,
                               std::vector<std::string>& errors);

}  // namespace sb::cli
