#pragma once
// Runs a RobotServer in real time: one cycle per control period on absolute CLOCK_MONOTONIC
// deadlines (as strut-fw does, with the same missed-deadline rule: firmware/app/cycle_pacer.hpp),
// until the server's duration is over or `stop` is set.
#include <atomic>
#include <functional>

#include "sim_hal/hil/robot_server.hpp"

namespace sb::sim::hil {

// A late cycle runs the physics of the periods it lost, at most this many, so that simulated time
// keeps pace with the boards' clocks; beyond it the robot falls behind the wall.
inline constexpr int kMaxCatchUpPeriods = 10;

// after_cycle (optional) sees the server after every cycle, on the calling thread.
DeadlineStats run_realtime(RobotServer& server, const std::atomic<bool>& stop,
                           const std::function<void(const RobotServer&)>& after_cycle = nullptr);

}  // namespace sb::sim::hil
