#include "tools/cli/hil_serve.hpp"

#include <cstdio>
#include <optional>
#include <stdexcept>

#include "hal/linux/socketcan_port.hpp"
#include "sim_hal/hil/server_loop.hpp"
#include "tools/cli/hil_drive_buses.hpp"
#include "tools/cli/hil_json.hpp"
#include "tools/cli/hil_status_line.hpp"
#include "tools/cli/hil_stop_signal.hpp"
#include "tools/cli/progress.hpp"

namespace sb::cli {

void run_hil_serve(const HilServeArgs& a) {
  sim::hil::ServerOptions options = a.common.resolve();
  options.trajectory_csv = a.trajectory_csv;
  install_hil_stop_handlers();
  hal::SocketCanOpenResult opened = hal::SocketCanPort::open(a.common.bus.c_str());
  if (!opened.port) throw std::runtime_error(opened.error.message());
  std::optional<HilDriveBuses> drives;
  if (options.cia402) drives.emplace(a.common.drive_bus_names(), options.drive_faults);
  sim::hil::RobotServer server(*opened.port, options);
  if (drives) server.set_drive_buses(&drives->buses());
  if (!server.init()) {
    std::fprintf(stderr, "superball hil serve: warning: %s refused the CAN filters\n",
                 a.common.bus.c_str());
  }
  Progress progress("hil serve", !a.common.quiet);
  const double duration_s = a.common.duration_s;
  std::uint64_t cycles = 0;
  sim::hil::run_realtime(server, hil_stop_requested(), [&](const sim::hil::RobotServer& s) {
    // The live line every 10 cycles: reading the clock is itself a syscall in the UML sandbox.
    if (a.common.quiet || ++cycles % 10 != 0) return;
    const sim::hil::ServerSnapshot snap = s.snapshot();
    progress.update(duration_s > 0 ? snap.run_time_s / duration_s : 0.0,
                    hil_status_text(snap, snap.bus_load_seen));
  });
  progress.finish("");
  const nlohmann::json j = to_json(server.summary());
  std::printf("%s\n", a.common.json ? j.dump().c_str() : j.dump(2).c_str());
}

}  // namespace sb::cli
