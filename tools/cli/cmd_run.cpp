// superball run: one closed-loop episode of the six firmware boards and the virtual robot.
#include <chrono>
#include <cstdio>
#include <memory>

#include "firmware/strut_node.hpp"
#include "sim_hal/episode/trajectory_logger.hpp"
#include "sim_hal/episode/trajectory_meta.hpp"
#include "sim_hal/virtual_robot.hpp"
#include "tools/cli/commands.hpp"
#include "tools/cli/progress.hpp"
#include "tools/cli/run_options.hpp"
#include "tools/cli/run_summary_json.hpp"

namespace sb::cli {
namespace {

// What each board's status frame says this cycle, for the trajectory's board columns.
sim::BoardTraces board_traces(const sim::LockstepRunner& r) {
  sim::BoardTraces traces{};
  for (int s = 0; s < topo::kRods; ++s) {
    if (!r.board_running(s)) continue;
    const fw::StrutTelemetry& t = r.node(s).telemetry();
    traces[static_cast<std::size_t>(s)] = {true,
                                           t.face.face,
                                           t.flop_state,
                                           t.fault_word,
                                           static_cast<int>(t.recovery),
                                           t.recovery_gave_up};
  }
  return traces;
}

struct RunArgs {
  ClosedLoopOptions loop;
  bool json = false;
  bool quiet = false;
  std::string trajectory_path;
  double trajectory_rate_hz = sim::kTrajectoryRate_hz;
};

void run_command(const RunArgs& a) {
  const sim::RunOptions options = a.loop.resolve();
  Progress progress("run", !a.quiet);
  const auto start = std::chrono::steady_clock::now();
  std::unique_ptr<sim::TrajectoryLogger> trajectory;
  if (!a.trajectory_path.empty()) {
    trajectory = std::make_unique<sim::TrajectoryLogger>(a.trajectory_path, a.trajectory_rate_hz,
                                                         options.sim.control_rate_hz, true);
    std::vector<std::array<double, 2>> targets;
    for (const sim::Target& t : options.targets) targets.push_back({t.x_m, t.y_m});
    sim::write_trajectory_meta(a.trajectory_path, options.sim, targets, options.reach_radius_m,
                               options.settle_s);
  }
  const sim::RunSummary s = sim::run_closed_loop(options, [&](const sim::LockstepRunner& r) {
    if (trajectory) {
      const sim::BoardTraces boards = board_traces(r);
      trajectory->record(r.robot(), &boards);
    }
    if (!progress.due()) return;
    const sim::Vec3 com = r.robot().com();
    char text[160];
    std::snprintf(text, sizeof text, "t=%.1fs pos=(%.2f,%.2f) to target %.2fm face %d",
                  r.control_time_s(), com.x, com.y, r.navigator().distance_to_target_m(com),
                  r.robot().face_down());
    progress.update(r.control_time_s() / options.duration_s, text);
  });
  progress.finish("");
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  nlohmann::json j = to_json(s);
  // Wall-clock figures are reported beside the summary, never inside it: the summary is a pure
  // function of (options, seed).
  j["wall_s"] = wall_s;
  j["real_time_factor"] = wall_s > 0 ? (options.settle_s + s.duration_s) / wall_s : 0.0;
  std::printf("%s\n", a.json ? j.dump().c_str() : j.dump(2).c_str());
  // stdout stays one JSON document; the plain line is for the person watching.
  if (!a.json) std::fprintf(stderr, "%s\n", figures_line(s.figures).c_str());
}

}  // namespace

void register_run_command(CLI::App& app) {
  auto args = std::make_shared<RunArgs>();
  CLI::App* cmd = app.add_subcommand("run", "one closed-loop episode: firmware x6 + virtual robot");
  args->loop.add_to(*cmd);
  cmd->add_flag("--json", args->json, "print the summary as one JSON line");
  cmd->add_flag("--quiet", args->quiet, "no progress line");
  cmd->add_option("--trajectory", args->trajectory_path, "write the trajectory CSV here");
  cmd->add_option("--trajectory-rate", args->trajectory_rate_hz, "trajectory rows per second")
      ->check(CLI::PositiveNumber);
  cmd->callback([args] { run_command(*args); });
}

}  // namespace sb::cli
