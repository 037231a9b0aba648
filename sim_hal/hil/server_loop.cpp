#include "sim_hal/hil/server_loop.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "firmware/app/cycle_pacer.hpp"
#include "hal/linux/monotonic_clock.hpp"
#include "sim_hal/virtual_robot.hpp"

namespace sb::sim::hil {

DeadlineStats run_realtime(RobotServer& server, const std::atomic<bool>& stop,
                           const std::function<void(const RobotServer&)>& after_cycle) {
  const hal::MonotonicClock clock;
  const auto period_us =
      static_cast<std::uint32_t>(std::lround(1e6 / server.robot().config().control_rate_hz));
  fw::app::CyclePacer pacer(period_us, clock.now_us());
  DeadlineStats d;
  while (!stop.load(std::memory_order_relaxed) && !server.done()) {
    clock.sleep_until_us(pacer.next_deadline_us());
    if (stop.load(std::memory_order_relaxed)) break;
    const std::uint64_t now_us = clock.now_us();
    const std::uint64_t skipped_before = pacer.skipped_cycles();
    pacer.on_cycle_start(now_us);
    const auto lost = static_cast<int>(
        std::min<std::uint64_t>(pacer.skipped_cycles() - skipped_before, kMaxCatchUpPeriods));
    d.missed_deadlines = pacer.missed_deadlines();
    d.skipped_cycles = pacer.skipped_cycles();
    d.max_late_us = pacer.max_late_us();
    server.set_deadlines(d);
    server.cycle(now_us, lost);
    if (after_cycle) after_cycle(server);
  }
  return d;
}

}  // namespace sb::sim::hil
