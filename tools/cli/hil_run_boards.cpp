#include "tools/cli/hil_run_boards.hpp"

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <stdexcept>

#ifndef SB_STRUT_FW_PATH
#define SB_STRUT_FW_PATH ""
#endif

namespace sb::cli {

std::string strut_fw_path(const std::string& given) {
  std::string p = given.empty() ? std::string(SB_STRUT_FW_PATH) : given;
  if (p.empty()) {
    throw std::runtime_error("this superball was built without strut-fw; pass --strut-fw PATH");
  }
  if (access(p.c_str(), X_OK) != 0) {
    throw std::runtime_error("strut-fw '" + p +
                             "' is not an executable file (build the strut-fw "
                             "target, or pass --strut-fw PATH)");
  }
  return p;
}

void BoardSupervisor::spawn_all() {
  for (int s = 0; s < topo::kRods; ++s) spawn(s);
}

void BoardSupervisor::spawn(int strut) {
  Board& b = boards_[static_cast<std::size_t>(strut)];
  BoardRun r;
  r.stats_path = (s_.dir / ("strut" + std::to_string(strut) + ".run" +
                            std::to_string(b.runs.size()) + ".json"))
                     .string();
  char duration[32];
  std::snprintf(duration, sizeof duration, "%.3f", s_.board_duration_s);
  std::vector<std::string> argv = s_.commands[static_cast<std::size_t>(strut)];
  argv.insert(argv.end(), {"--bus", s_.bus, "--strut", std::to_string(strut), "--duration",
                           duration, "--stats-json", r.stats_path});
  if (!s_.drive_buses.empty()) {
    argv.insert(argv.end(), {"--drives", "cia402", "--drive-bus",
                             s_.drive_buses[static_cast<std::size_t>(strut)]});
  }
  if (!s_.store_dir.empty()) {
    const std::filesystem::path store = s_.store_dir / ("strut" + std::to_string(strut));
    std::filesystem::create_directories(store);
    argv.insert(argv.end(), {"--store", store.string()});
  }
  r.pid = spawn_process(argv, (s_.dir / ("strut" + std::to_string(strut) + ".log")).string());
  guard_.add(r.pid);
  b.runs.push_back(r);
}

void BoardSupervisor::apply_kills(const sim::hil::ServerSnapshot& snap) {
  if (!snap.armed) return;
  for (KillSpec& k : s_.kills) {
    Board& b = boards_[static_cast<std::size_t>(k.when.strut)];
    if (!k.killed && snap.run_time_s >= k.when.time_s) {
      k.killed = true;
      if (!b.running()) continue;
      BoardRun& r = b.runs.back();
      kill(r.pid, SIGKILL);
      int status = 0;
      rusage usage{};
      if (wait4(r.pid, &status, 0, &usage) == r.pid) r.cpu_s = cpu_seconds(usage);
      guard_.forget(r.pid);
      r.killed_by_us = true;
      r.end = "killed (SIGKILL) at t=" + std::to_string(snap.run_time_s);
    }
    if (k.killed && !k.restarted && k.when.restart_time_s >= 0 &&
        snap.run_time_s >= k.when.restart_time_s) {
      k.restarted = true;
      if (!b.running()) spawn(k.when.strut);
    }
  }
}

void BoardSupervisor::reap_unexpected(double run_time_s, std::vector<std::string>& errors) {
  // One wait4(-1) per wake-up, not one per board: every child of this process is a board.
  while (true) {
    int status = 0;
    rusage usage{};
    const pid_t pid = wait4(-1, &status, WNOHANG, &usage);
    if (pid <= 0) return;
    int s = -1;
    for (int i = 0; i < topo::kRods; ++i) {
      const Board& b = boards_[static_cast<std::size_t>(i)];
      if (b.running() && b.runs.back().pid == pid) s = i;
    }
    if (s < 0) continue;
    BoardRun& r = boards_[static_cast<std::size_t>(s)].runs.back();
    guard_.forget(r.pid);
    r.cpu_s = cpu_seconds(usage);
    r.end = describe_wait_status(status);
    char msg[160];
    std::snprintf(msg, sizeof msg, "strut-fw %d (pid %d) ended on its own at t=%.2fs: %s", s,
                  static_cast<int>(r.pid), run_time_s, r.end.c_str());
    errors.emplace_back(msg);
    std::fprintf(stderr, "\nsuperball hil run: %s (see %s)\n", msg,
                 (s_.dir / ("strut" + std::to_string(s) + ".log")).c_str());
  }
}

void BoardSupervisor::stop_all(std::vector<std::string>& errors) {
  std::vector<pid_t> pids;
  std::vector<BoardRun*> runs;
  for (Board& b : boards_) {
    if (!b.running()) continue;
    pids.push_back(b.runs.back().pid);
    runs.push_back(&b.runs.back());
  }
  const std::vector<ChildEnd> ends = terminate_processes(pids, s_.grace_s);
  for (std::size_t i = 0; i < pids.size(); ++i) {
    guard_.forget(pids[i]);
    runs[i]->end = describe_wait_status(ends[i].status);
    runs[i]->cpu_s = ends[i].cpu_s;
    if (ends[i].status != 0) {
      errors.push_back("strut-fw pid " + std::to_string(pids[i]) +
                       " did not stop cleanly on SIGTERM: " + runs[i]->end);
    }
  }
}

}  // namespace sb::cli
