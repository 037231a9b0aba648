#include "tools/cli/hil_run.hpp"

#include <sys/resource.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "firmware/protocol/message_table.hpp"
#include "hal/linux/monotonic_clock.hpp"
#include "hal/linux/socketcan_port.hpp"
#include "policies/generated_pool.hpp"
#include "policies/pool_file.hpp"
#include "sim_hal/hil/server_loop.hpp"
#include "tools/cli/commands.hpp"
#include "tools/cli/hil_children.hpp"
#include "tools/cli/hil_json.hpp"
#include "tools/cli/hil_monitor.hpp"
#include "tools/cli/hil_status_line.hpp"
#include "tools/cli/hil_stop_signal.hpp"
#include "tools/cli/hil_storm.hpp"
#include "tools/cli/progress.hpp"

#ifndef SB_STRUT_FW_PATH
#define SB_STRUT_FW_PATH ""
#endif

namespace sb::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// The monitor, the fault schedule and the live line wake this often. Every wake-up is a context
// switch and a few syscalls, which inside the UML sandbox (one CPU, ~30x dearer syscalls) are
// taken from the seven real-time processes; the monitor's 8 MiB receive buffer holds far more
// than 50 ms of a full bus, and kills land within 50 ms of their time.
constexpr std::uint64_t kLoopPeriod_us = 50'000;
// strut-fw also stops by itself this long after the run should have ended, so that even a
// parent killed with SIGKILL leaves no board running for good.
constexpr double kBoardSelfStopMargin_s = 30.0;

struct KillSpec {
  int strut = 0;
  double at_s = 0.0;
  double restart_s = -1.0;
  bool killed = false;
  bool restarted = false;
};

std::vector<KillSpec> parse_kills(const std::vector<std::string>& specs) {
  std::vector<KillSpec> out;
  for (const std::string& k : specs) {
    KillSpec s;
    char at = 0;
    std::stringstream in(k);
    if (!(in >> s.strut >> at >> s.at_s) || at != '@' || s.strut < 0 || s.strut > 5 || s.at_s < 0) {
      throw std::runtime_error("--kill '" + k + "' is not STRUT@T[-RESTART_T] with STRUT 0-5");
    }
    char dash = 0;
    if (in >> dash) {
      if (dash != '-' || !(in >> s.restart_s) || s.restart_s <= s.at_s || !(in >> std::ws).eof()) {
        throw std::runtime_error("--kill '" + k + "': restart must be written -RESTART_T, after T");
      }
    }
    out.push_back(s);
  }
  return out;
}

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

fs::path make_run_dir(const std::string& log_dir, bool& temporary) {
  temporary = log_dir.empty();
  if (!temporary) {
    std::error_code ec;
    fs::create_directories(log_dir, ec);
    if (ec)
      throw std::runtime_error(log_dir + ": cannot create the log directory: " + ec.message());
    return fs::path(log_dir);
  }
  std::string tmpl = (fs::temp_directory_path() / "superball-hil.XXXXXX").string();
  if (mkdtemp(tmpl.data()) == nullptr) throw std::runtime_error("cannot create a temp directory");
  return fs::path(tmpl);
}

// The pool the boards run is the one compiled into strut-fw; uploading another over CAN is the
// policy-upload issue's. Until then a different --pool must not pass silently.
void check_requested_pool(const std::string& pool_path, json& pool_json) {
  pool_json["builtin_crc32"] = policies::kBuiltinPool.crc32;
  pool_json["builtin_source"] = std::string(policies::kBuiltinPoolSource);
  if (pool_path.empty()) return;
  const fw::Pool requested = policies::load_pool_file(pool_path);
  pool_json["requested"] = pool_path;
  pool_json["requested_crc32"] = requested.crc32;
  const bool same = requested.crc32 == policies::kBuiltinPool.crc32;
  pool_json["requested_is_builtin"] = same;
  if (!same) {
    std::fprintf(stderr,
                 "superball hil run: warning: --pool %s (crc32 %08x) is not the pool compiled into "
                 "strut-fw (%s, crc32 %08x); the boards run their built-in pool until pools can "
                 "be uploaded over CAN\n",
                 pool_path.c_str(), requested.crc32, policies::kBuiltinPoolSource,
                 policies::kBuiltinPool.crc32);
  }
}

struct BoardRun {
  pid_t pid = -1;
  std::string stats_path;
  std::string end;  // how it ended
  bool killed_by_us = false;
  double cpu_s = -1.0;  // user + system, from wait4; -1 when not known
};

struct Board {
  std::vector<BoardRun> runs;
  bool running() const { return !runs.empty() && runs.back().end.empty(); }
};

// What the server thread publishes for the live line and the fault schedule.
struct SharedView {
  std::mutex mutex;
  sim::hil::ServerSnapshot snapshot;
  bool finished = false;
  std::string error;
  double server_cpu_s = -1.0;
};

json read_json_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) return nullptr;
  try {
    return json::parse(in);
  } catch (const json::exception&) {
    return nullptr;
  }
}

class HilRun {
 public:
  explicit HilRun(const HilRunArgs& a) : a_(a), guard_(a.grace_s) {}
  void run();

 private:
  void spawn_board(int strut);
  void apply_faults(const sim::hil::ServerSnapshot& snap);
  void reap_unexpected(double run_time_s);
  void stop_boards();
  json summary(const sim::hil::ServerSummary& s);

  const HilRunArgs& a_;
  std::string strut_fw_;
  fs::path dir_;
  bool temporary_dir_ = false;
  double board_duration_s_ = 0.0;
  std::vector<KillSpec> kills_;
  std::array<Board, topo::kRods> boards_{};
  ChildGuard guard_;
  std::vector<std::string> errors_;
  json pool_json_ = json::object();
  std::optional<BusMonitor> monitor_;
  std::optional<FrameStorm> storm_;
  std::uint64_t bits_at_arm_ = 0;
  std::uint64_t arm_us_ = 0;
  std::uint64_t end_us_ = 0;
  double server_cpu_s_ = -1.0;
};

void HilRun::spawn_board(int strut) {
  Board& b = boards_[static_cast<std::size_t>(strut)];
  BoardRun r;
  r.stats_path =
      (dir_ / ("strut" + std::to_string(strut) + ".run" + std::to_string(b.runs.size()) + ".json"))
          .string();
  char duration[32];
  std::snprintf(duration, sizeof duration, "%.3f", board_duration_s_);
  r.pid = spawn_process({strut_fw_, "--bus", a_.common.bus, "--strut", std::to_string(strut),
                         "--duration", duration, "--stats-json", r.stats_path},
                        (dir_ / ("strut" + std::to_string(strut) + ".log")).string());
  guard_.add(r.pid);
  b.runs.push_back(r);
}

void HilRun::apply_faults(const sim::hil::ServerSnapshot& snap) {
  if (!snap.armed) return;
  for (KillSpec& k : kills_) {
    Board& b = boards_[static_cast<std::size_t>(k.strut)];
    if (!k.killed && snap.run_time_s >= k.at_s) {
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
    if (k.killed && !k.restarted && k.restart_s >= 0 && snap.run_time_s >= k.restart_s) {
      k.restarted = true;
      if (!b.running()) spawn_board(k.strut);
    }
  }
}

void HilRun::reap_unexpected(double run_time_s) {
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
    errors_.emplace_back(msg);
    std::fprintf(stderr, "\nsuperball hil run: %s (see %s)\n", msg,
                 (dir_ / ("strut" + std::to_string(s) + ".log")).c_str());
  }
}

void HilRun::stop_boards() {
  std::vector<pid_t> pids;
  std::vector<BoardRun*> runs;
  for (Board& b : boards_) {
    if (!b.running()) continue;
    pids.push_back(b.runs.back().pid);
    runs.push_back(&b.runs.back());
  }
  const std::vector<ChildEnd> ends = terminate_processes(pids, a_.grace_s);
  for (std::size_t i = 0; i < pids.size(); ++i) {
    guard_.forget(pids[i]);
    runs[i]->end = describe_wait_status(ends[i].status);
    runs[i]->cpu_s = ends[i].cpu_s;
    if (ends[i].status != 0) {
      errors_.push_back("strut-fw pid " + std::to_string(pids[i]) +
                        " did not stop cleanly on SIGTERM: " + runs[i]->end);
    }
  }
}

void HilRun::run() {
  sim::hil::ServerOptions options = a_.common.resolve();
  kills_ = parse_kills(a_.kills);
  strut_fw_ = strut_fw_path(a_.strut_fw);
  check_requested_pool(a_.pool_path, pool_json_);
  dir_ = make_run_dir(a_.log_dir, temporary_dir_);
  if (!temporary_dir_) options.trajectory_csv = (dir_ / "trajectory.csv").string();
  board_duration_s_ = options.wait_boards_s + options.duration_s + kBoardSelfStopMargin_s;
  install_hil_stop_handlers();

  monitor_.emplace(a_.common.bus, temporary_dir_ ? "" : (dir_ / "bus.log").string());
  hal::SocketCanOpenResult opened = hal::SocketCanPort::open(a_.common.bus.c_str());
  if (!opened.port) throw std::runtime_error(opened.error.message());
  sim::hil::RobotServer server(*opened.port, options);
  if (!server.init()) errors_.push_back("the bus refused the server's CAN filters");
  if (a_.storm) storm_.emplace(a_.common.bus, a_.storm_rate_per_s, options.seed);

  SharedView view;
  std::atomic<bool> server_stop{false};
  std::thread server_thread([&] {
    try {
      sim::hil::run_realtime(server, server_stop, [&](const sim::hil::RobotServer& s) {
        const sim::hil::ServerSnapshot snap = s.snapshot();
        const std::lock_guard<std::mutex> lock(view.mutex);
        view.snapshot = snap;
      });
    } catch (const std::exception& e) {
      const std::lock_guard<std::mutex> lock(view.mutex);
      view.error = e.what();
    }
    rusage usage{};
    getrusage(RUSAGE_THREAD, &usage);
    const std::lock_guard<std::mutex> lock(view.mutex);
    view.server_cpu_s = cpu_seconds(usage);
    view.finished = true;
  });
  // Whatever happens below, the server thread is stopped and joined before `server` goes.
  struct Joiner {
    std::atomic<bool>& stop;
    std::thread& t;
    ~Joiner() {
      stop = true;
      if (t.joinable()) t.join();
    }
  } joiner{server_stop, server_thread};

  for (int s = 0; s < topo::kRods; ++s) spawn_board(s);

  Progress progress("hil run", !a_.common.quiet);
  const hal::MonotonicClock clock;
  std::uint64_t next_us = clock.now_us();
  std::uint64_t iteration = 0;
  sim::hil::ServerSnapshot snap;
  while (true) {
    next_us += kLoopPeriod_us;
    const std::uint64_t now0 = clock.now_us();
    if (next_us < now0) next_us = now0;  // fell behind: do not run back to back
    clock.sleep_until_us(next_us);
    const std::uint64_t now_us = clock.now_us();
    monitor_->drain();
    bool finished = false;
    {
      const std::lock_guard<std::mutex> lock(view.mutex);
      snap = view.snapshot;
      finished = view.finished;
    }
    if (snap.armed && arm_us_ == 0) {
      arm_us_ = now_us;
      bits_at_arm_ = monitor_->counts().bits;
    }
    if (storm_ && snap.armed) storm_->tick(now_us);
    apply_faults(snap);
    if (iteration % 2 == 0) reap_unexpected(snap.run_time_s);
    if (++iteration % 4 == 0 && !a_.common.quiet) {
      const double t_s = arm_us_ > 0 ? static_cast<double>(now_us - arm_us_) * 1e-6 : 0.0;
      const double load =
          t_s > 0 ? static_cast<double>(monitor_->counts().bits - bits_at_arm_) / (1e6 * t_s) : 0.0;
      progress.update(snap.run_time_s / options.duration_s, hil_status_text(snap, load));
    }
    if (finished || snap.done || hil_stop_requested().load()) break;
  }
  end_us_ = clock.now_us();
  server_stop = true;
  server_thread.join();
  progress.finish("");
  {
    const std::lock_guard<std::mutex> lock(view.mutex);
    if (!view.error.empty()) errors_.push_back("virtual robot server: " + view.error);
    server_cpu_s_ = view.server_cpu_s;
  }
  if (hil_stop_requested().load()) errors_.push_back("stopped by a signal before the end");
  const sim::hil::ServerSummary s = server.summary();
  stop_boards();
  monitor_->drain();
  if (!monitor_->finish()) errors_.push_back("writing the candump log failed");

  const json j = summary(s);
  if (!temporary_dir_) std::ofstream(dir_ / "summary.json") << j.dump(2) << "\n";
  std::printf("%s\n", a_.common.json ? j.dump().c_str() : j.dump(2).c_str());
  if (temporary_dir_) {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  if (!errors_.empty()) set_exit_code(1);
}

json HilRun::summary(const sim::hil::ServerSummary& s) {
  json server = to_json(s);

  // Deadlines: the server's and every board process's own count (strut-fw --stats-json).
  std::uint64_t missed = s.deadlines.missed_deadlines;
  std::uint64_t cycles = s.cycles;
  json processes = json::array();
  json strut_missed = json::array();
  for (int i = 0; i < topo::kRods; ++i) {
    std::uint64_t m = 0;
    json runs = json::array();
    for (const BoardRun& r : boards_[static_cast<std::size_t>(i)].runs) {
      json stats = read_json_file(r.stats_path);
      if (stats.is_object()) {
        m += stats.value("missed_deadlines", std::uint64_t{0});
        cycles += stats.value("cycles", std::uint64_t{0});
      } else if (!r.killed_by_us) {
        errors_.push_back("strut-fw " + std::to_string(i) + " wrote no statistics to " +
                          r.stats_path);
      }
      runs.push_back({{"pid", r.pid}, {"end", r.end}, {"cpu_s", r.cpu_s}, {"stats", stats}});
    }
    missed += m;
    strut_missed.push_back(m);
    processes.push_back({{"strut", i}, {"runs", runs}});
  }

  // Whole-bus figures from the monitor, over the armed part of the run.
  const MonitorCounts& mc = monitor_->counts();
  const double armed_s = arm_us_ > 0 ? static_cast<double>(end_us_ - arm_us_) * 1e-6 : 0.0;
  const double bus_load =
      armed_s > 0 ? static_cast<double>(mc.bits - bits_at_arm_) / (1e6 * armed_s) : 0.0;
  json by_message = json::object();
  for (const fw::proto::MessageDesc& m : fw::proto::kMessages) {
    by_message[m.name] = mc.by_message[static_cast<std::size_t>(m.key)];
  }

  // Which pool the boards really ran, from their status frames.
  const auto builtin_crc8 = static_cast<std::uint8_t>(policies::kBuiltinPool.crc32 & 0xFFu);
  json crc8 = json::array();
  bool boards_run_builtin = true;
  for (const sim::hil::StrutRecord& r : s.struts) {
    crc8.push_back(r.last.pool_crc8);
    if (r.heard && r.last.pool_crc8 != builtin_crc8) boards_run_builtin = false;
  }
  pool_json_["boards_pool_crc8"] = crc8;
  pool_json_["boards_run_builtin"] = boards_run_builtin;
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
  json cpu = {{"server_thread_s", server_cpu_s_}, {"superball_process_s", cpu_seconds(self)}};
  json strut_cpu = json::array();
  for (const Board& b : boards_) {
    double c = 0.0;
    for (const BoardRun& r : b.runs) c += std::max(0.0, r.cpu_s);
    strut_cpu.push_back(c);
  }
  cpu["struts_s"] = strut_cpu;

  return {
      {"bus", a_.common.bus},
      {"cpu", cpu},
      {"seed", a_.common.seed},
      {"duration_s", s.run_time_s},
      {"progress_toward_goal_m", s.progress_toward_goal_m},
      {"displacement_m", s.displacement_m},
      {"distance_to_target_m", s.distance_to_target_m},
      {"final_position_m", server["final_position_m"]},
      {"targets_reached", s.targets_reached},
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
        {"storm_sent", storm_ ? storm_->sent() : 0},
        {"server", server["frames"]}}},
      {"bus_load", bus_load},
      {"bus_bits", mc.bits - bits_at_arm_},
      {"pool", pool_json_},
      {"processes", processes},
      {"server", server},
      {"log_dir", temporary_dir_ ? "" : dir_.string()},
      {"errors", errors_},
  };
}

}  // namespace

void run_hil(const HilRunArgs& args) {
  HilRun run(args);
  run.run();
}

}  // namespace sb::cli
