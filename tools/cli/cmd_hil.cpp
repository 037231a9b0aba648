// superball hil serve|run: hardware-in-the-loop on a SocketCAN bus (vcan0 under tools/vcan-sandbox
// on a machine whose kernel has no CAN).
#include <memory>

#include "tools/cli/commands.hpp"
#include "tools/cli/hil_run.hpp"
#include "tools/cli/hil_serve.hpp"

namespace sb::cli {

void register_hil_command(CLI::App& app) {
  CLI::App* hil = app.add_subcommand(
      "hil", "hardware-in-the-loop: the virtual robot and six strut-fw processes on a CAN bus");
  hil->require_subcommand(1);

  auto serve = std::make_shared<HilServeArgs>();
  CLI::App* s = hil->add_subcommand(
      "serve", "the virtual robot alone: motors, endcap sensors and navigator on --bus");
  serve->common.add_to(*s, false);
  s->add_option("--trajectory", serve->trajectory_csv, "write the trajectory as CSV");
  s->callback([serve] { run_hil_serve(*serve); });

  auto run = std::make_shared<HilRunArgs>();
  CLI::App* r = hil->add_subcommand(
      "run", "the virtual robot, six strut-fw processes and a bus monitor, then a JSON summary");
  run->common.add_to(*r, true);
  r->add_option("--pool", run->pool_path,
                "pool file; the boards run the pool compiled into strut-fw (a warning says when "
                "this one differs)")
      ->check(CLI::ExistingFile);
  r->add_option("--strut-fw", run->strut_fw, "strut-fw executable; default: the one built here");
  r->add_option("--emulate", run->emulate,
                "run these boards as cross-built board images under qemu-user: STRUT=ARCH,... "
                "(ARCH arm64 or armhf), e.g. 0=arm64,3=armhf");
  r->add_option("--strut-fw-arm64", run->strut_fw_arm64,
                "with --emulate: strut-fw built by the arm64 preset");
  r->add_option("--strut-fw-armhf", run->strut_fw_armhf,
                "with --emulate: strut-fw built by the armhf preset");
  r->add_option("--log-dir", run->log_dir,
                "keep bus.log (candump -L), trajectory.csv, board logs and stats, summary.json");
  r->add_option("--kill", run->kills,
                "SIGKILL a board at T s of run time, restart it at RESTART_T: STRUT@T[-RESTART_T]");
  r->add_flag("--storm", run->storm, "flood the bus with random frames on every id");
  r->add_option("--storm-rate", run->storm_rate_per_s, "garbage frames per second of --storm")
      ->check(CLI::PositiveNumber);
  r->add_option("--grace", run->grace_s, "seconds from SIGTERM to SIGKILL when stopping boards")
      ->check(CLI::NonNegativeNumber);
  r->add_option("--store", run->store_dir,
                "give each board a policy store, DIR/strut0..5 (created when missing): a board "
                "runs its store's active pool, keeps its e-stop latch there, and `superball "
                "upload` writes the inactive slot (default: new stores in the run directory)");
  r->callback([run] { run_hil(*run); });
}

}  // namespace sb::cli
