#include "tools/cli/hil_run.hpp"

#include <sys/resource.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <thread>
#include <utility>

#include "firmware/protocol/bus_load.hpp"
#include "hal/linux/monotonic_clock.hpp"
#include "hal/linux/socketcan_port.hpp"
#include "policies/generated_pool.hpp"
#include "policies/pool_file.hpp"
#include "sim_hal/hil/server_loop.hpp"
#include "tools/cli/board_emulation.hpp"
#include "tools/cli/commands.hpp"
#include "tools/cli/hil_drive_buses.hpp"
#include "tools/cli/hil_monitor.hpp"
#include "tools/cli/hil_run_boards.hpp"
#include "tools/cli/hil_run_summary.hpp"
#include "tools/cli/hil_status_line.hpp"
#include "tools/cli/hil_stop_signal.hpp"
#include "tools/cli/hil_storm.hpp"
#include "tools/cli/kill_spec.hpp"
#include "tools/cli/progress.hpp"
#include "tools/cli/run_summary_json.hpp"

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

// What the server thread publishes for the live line and the fault schedule.
struct SharedView {
  std::mutex mutex;
  sim::hil::ServerSnapshot snapshot;
  bool finished = false;
  std::string error;
  double server_cpu_s = -1.0;
};

class HilRun {
 public:
  explicit HilRun(const HilRunArgs& a) : a_(a) {}
  void run();

 private:
  const HilRunArgs& a_;
  fs::path dir_;
  bool temporary_dir_ = false;
  std::optional<BoardSupervisor> boards_;
  std::vector<std::string> errors_;
  json pool_json_ = json::object();
  std::optional<BusMonitor> monitor_;
  std::optional<FrameStorm> storm_;
  std::optional<BusMonitor> drive_monitor_;  // strut 0's drive bus, with --drives cia402
  std::uint64_t bits_at_arm_ = 0;
  std::uint64_t arm_us_ = 0;
  std::uint64_t end_us_ = 0;
  double server_cpu_s_ = -1.0;
};

void HilRun::run() {
  sim::hil::ServerOptions options = a_.common.resolve();
  std::vector<KillSpec> kills;
  for (const std::string& k : a_.kills) kills.push_back({parse_kill_spec(k)});
  const BoardImages images = parse_emulate_spec(a_.emulate);
  const auto commands = board_commands(strut_fw_path(a_.strut_fw), images,
                                       EmulatedImages{a_.strut_fw_arm64, a_.strut_fw_armhf});
  check_requested_pool(a_.pool_path, pool_json_);
  dir_ = make_run_dir(a_.log_dir, temporary_dir_);
  if (!temporary_dir_) options.trajectory_csv = (dir_ / "trajectory.csv").string();
  const std::vector<std::string> drive_buses =
      options.cia402 ? a_.common.drive_bus_names() : std::vector<std::string>{};
  // Every board keeps its e-stop latch in a store. Without --store, each gets a new one in the
  // run directory, so a run starts as a robot fresh from the flash and a restarted board keeps
  // what it latched.
  fs::path store_dir = a_.store_dir;
  if (store_dir.empty()) {
    store_dir = dir_ / "stores";
    fs::remove_all(store_dir);
  }
  boards_.emplace(
      BoardSupervisor::Setup{commands, a_.common.bus, dir_,
                             options.wait_boards_s + options.duration_s + kBoardSelfStopMargin_s,
                             a_.grace_s, std::move(kills), store_dir, drive_buses});
  install_hil_stop_handlers();

  monitor_.emplace(a_.common.bus, temporary_dir_ ? "" : (dir_ / "bus.log").string());
  hal::SocketCanOpenResult opened = hal::SocketCanPort::open(a_.common.bus.c_str());
  if (!opened.port) throw std::runtime_error(opened.error.message());
  // The drive buses before the server, so that they outlive it.
  std::optional<HilDriveBuses> drives;
  if (options.cia402) {
    drives.emplace(drive_buses, options.drive_faults);
    drive_monitor_.emplace(drive_buses[0],
                           temporary_dir_ ? "" : (dir_ / "drive_bus0.log").string());
  }
  sim::hil::RobotServer server(*opened.port, options);
  if (drives) server.set_drive_buses(&drives->buses());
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

  boards_->spawn_all();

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
    if (drive_monitor_) drive_monitor_->drain();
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
    boards_->apply_kills(snap);
    if (iteration % 2 == 0) boards_->reap_unexpected(snap.run_time_s, errors_);
    if (++iteration % 4 == 0 && !a_.common.quiet) {
      const double t_s = arm_us_ > 0 ? static_cast<double>(now_us - arm_us_) * 1e-6 : 0.0;
      const double load = t_s > 0 ? static_cast<double>(monitor_->counts().bits - bits_at_arm_) /
                                        (fw::proto::kBitrate_bps * t_s)
                                  : 0.0;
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
  boards_->stop_all(errors_);
  monitor_->drain();
  if (!monitor_->finish()) errors_.push_back("writing the candump log failed");
  if (drive_monitor_) {
    drive_monitor_->drain();
    if (!drive_monitor_->finish()) errors_.push_back("writing the drive bus's candump log failed");
  }

  HilRunRecord record;
  record.bus = a_.common.bus;
  record.seed = a_.common.seed;
  record.images = images;
  record.server = &s;
  record.boards = &boards_->boards();
  record.bus_counts = &monitor_->counts();
  record.bits_at_arm = bits_at_arm_;
  record.arm_us = arm_us_;
  record.end_us = end_us_;
  record.server_cpu_s = server_cpu_s_;
  record.storm_sent = storm_ ? storm_->sent() : 0;
  record.log_dir = temporary_dir_ ? "" : dir_.string();
  const json j = hil_run_summary(record, pool_json_, errors_);
  if (!temporary_dir_) std::ofstream(dir_ / "summary.json") << j.dump(2) << "\n";
  std::printf("%s\n", a_.common.json ? j.dump().c_str() : j.dump(2).c_str());
  // stdout stays one JSON document; the plain line is for the person watching.
  if (!a_.common.json) std::fprintf(stderr, "%s\n", figures_line(s.figures).c_str());
  if (temporary_dir_) {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  if (!errors_.empty()) set_exit_code(1);
}

}  // namespace

void run_hil(const HilRunArgs& args) {
  HilRun run(args);
  run.run();
}

}  // namespace sb::cli
