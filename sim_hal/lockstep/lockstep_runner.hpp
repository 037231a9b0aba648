#pragma once
// The closed loop in one process and in simulated time only: six StrutNodes (the real firmware)
// exchanging real encoded frames on an in-process bus, the virtual robot playing their motors and
// endcap sensors, and a navigator sending the goal. Training and the experiments run on this.
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "firmware/config.hpp"
#include "firmware/control/pool.hpp"
#include "sim_hal/bus/in_process_bus.hpp"
#include "sim_hal/config/sim_config.hpp"
#include "sim_hal/lockstep/navigator.hpp"
#include "sim_hal/lockstep/run_figures.hpp"

namespace sb::fw {
class StrutNode;
}

namespace sb::sim {

class VirtualRobot;

struct BoardKill {
  int strut = 0;
  double time_s = 0.0;           // the board stops and leaves the bus
  double restart_time_s = -1.0;  // < 0: it stays dead
};

// HIL's timing in a seeded form. Off, every board steps at the same instant and every frame has
// exactly one cycle of latency, so all six evaluate the same contact word in the same cycle; HIL's
// boards run at their own phases, and a frame reaches a board stepped later in the cycle at once,
// one stepped earlier a cycle later.
struct JitterOptions {
  bool board_phases = false;      // each board its own seeded phase within the cycle
  double phase_wobble_s = 0.001;  // each cycle, each phase moves by up to this much either way
};

struct RunOptions {
  SimConfig sim;  // includes start face/yaw, terrain and physical faults
  fw::Pool pool;
  fw::FirmwareConfig firmware;
  std::vector<Target> targets{{100.0, 0.0}};
  double reach_radius_m = 1.0;
  double duration_s = 60.0;          // of closed-loop control, after settling
  double settle_s = kStartSettle_s;  // the robot settles on its start face before the boards start
  std::uint64_t seed = 1;
  BusFaults bus_faults;
  JitterOptions jitter;
  std::vector<BoardKill> kills;
};

// What `--jitter` means, for run, train and the sweeps alike: board phases on, and this share of
// frames a cycle late unless a late share is already set.
inline constexpr double kJitterLateShare = 0.01;
void apply_jitter(RunOptions& options);

struct RunSummary {
  double duration_s = 0.0;
  double progress_toward_goal_m = 0.0;
  double speed_toward_goal_m_per_min = 0.0;
  double displacement_m = 0.0;  // straight-line, horizontal
  int targets_reached = 0;
  int flops = 0;  // changes of the ground-truth resting face
  double max_tension_N = 0.0;
  double mean_tension_N = 0.0;
  // Share of control cycles in which some cable is above the motors' stall tension
  // (motor.stall_tension_N): tension the motors could not have reeled in against.
  double share_over_stall_tension = 0.0;
  // Share of cycles at rest (on a face: the same three endcaps down for more than 10 cycles in a
  // row; or still on contacts that are no face) in which every running board's estimate is the
  // true face; see agreement_meter.hpp.
  double state_accuracy = 0.0;
  std::uint64_t rest_cycles = 0;
  // Physics steps with two rods touching, and the smallest rod clearance (negative: they
  // interpenetrate), settling included.
  std::uint64_t rod_contacts = 0;
  double min_rod_clearance_m = 0.0;
  std::uint64_t faceless_rest_cycles = 0;  // of rest_cycles: at rest on no face, never agreed
  // Cycles in which the running boards did not all hold the same face estimate, and the longest
  // such run.
  std::uint64_t disagreement_cycles = 0;
  int longest_disagreement_cycles = 0;
  std::uint8_t faults = 0;  // every fault bit any board reported during the run
  std::uint64_t cycles = 0;
  std::uint64_t bus_frames = 0;
  double bus_load = 0.0;  // of 1 Mbit/s, from the exact on-wire bits sent
  double final_x_m = 0.0;
  double final_y_m = 0.0;
  // Every stop, the recoveries and how the run ended (run_figures.hpp), as the HIL server has them.
  RunFigures figures;
};

class LockstepRunner {
 public:
  explicit LockstepRunner(const RunOptions& options);
  ~LockstepRunner();
  LockstepRunner(const LockstepRunner&) = delete;
  LockstepRunner& operator=(const LockstepRunner&) = delete;

  // One 10 ms control cycle: deliver frames, step the running boards, send the goal, step physics.
  void step_cycle();
  bool done() const;
  double control_time_s() const;
  RunSummary summary() const;

  const VirtualRobot& robot() const;
  VirtualRobot& robot();
  const fw::StrutNode& node(int strut) const;
  bool board_running(int strut) const;
  const Navigator& navigator() const;
  InProcessBus& bus();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Runs a whole episode; on_cycle (optional) sees the runner after every cycle.
RunSummary run_closed_loop(const RunOptions& options,
                           const std::function<void(const LockstepRunner&)>& on_cycle = nullptr);

}  // namespace sb::sim
