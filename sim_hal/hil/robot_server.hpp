#pragma once
// The virtual robot on a real CAN bus: the motors and endcap sensors of all six boards, and the
// navigator, served to six strut-fw processes over SocketCAN (vcan in HIL).
//
// Each cycle takes the boards' setpoint frames, moves the 24 cables, steps Bullet one control
// period, and sends every strut its endcap_contacts and muscle_rest_length frames (100 Hz), its
// muscle_tension frame, the goal and the heartbeats at their table periods, all in one batch.
// It watches the boards' status frames to measure what HIL is for: are the boards alive, do their
// face estimates match the ground truth. Bus accounting here covers only the frames the server
// sends and the classes it receives (setpoints, status): `hil run` measures the whole bus with a
// separate unfiltered monitor socket, so that the server is not woken for frames it does not use.
//
// The server does not keep time itself: cycle() is called by a real-time loop (server_loop.hpp)
// or a test.
#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "hal/can_port.hpp"
#include "sim_hal/config/sim_config.hpp"
#include "sim_hal/episode/trajectory_logger.hpp"
#include "sim_hal/hil/drive_buses.hpp"
#include "sim_hal/hil/server_port.hpp"
#include "sim_hal/hil/status_tracker.hpp"
#include "sim_hal/lockstep/agreement_meter.hpp"
#include "sim_hal/lockstep/navigator.hpp"
#include "sim_hal/lockstep/run_figures.hpp"
#include "sim_hal/physics/rod_contact_stats.hpp"
#include "sim_hal/util/rng.hpp"
#include "sim_hal/vec3.hpp"

namespace sb::sim {
class VirtualRobot;
}  // namespace sb::sim

namespace sb::sim::hil {

struct ServerOptions {
  SimConfig sim;
  std::uint64_t seed = 1;
  std::vector<Target> targets{{100.0, 0.0}};
  double reach_radius_m = 1.0;
  double settle_s =
      kStartSettle_s;           // simulated, before the first real-time cycle (as `superball run`)
  double duration_s = 0.0;      // of armed running; 0: until stopped
  double wait_boards_s = 10.0;  // arm once all six boards are alive, or after this long anyway
  double drop_probability = 0.0;  // fault injection: share of the server's own frames not sent
  std::string trajectory_csv;     // empty: no trajectory (else also its .meta.json)
  double trajectory_rate_hz = kTrajectoryRate_hz;
  double alive_timeout_s = 0.1;  // a board is missing when its last status is older
  double agreement_settle_s = kAgreementSettle_s;  // see agreement_meter.hpp
  // The muscles are CiA 402 drives on six drive buses (set_drive_buses before the first cycle);
  // the robot bus then carries no setpoint or feedback frames.
  bool cia402 = false;
  std::vector<DriveFaultSpec> drive_faults;
};

struct StrutView {
  bool alive = false;
  int face = -1;        // -1 unknown
  int flop_state = -1;  // -1 none
  std::uint8_t fault_word = 0;
  fw::RecoveryKind recovery = fw::RecoveryKind::kNone;
  bool recovery_gave_up = false;
};

// What a live display needs, cheap to copy every cycle.
struct ServerSnapshot {
  bool armed = false;
  bool done = false;
  double run_time_s = 0.0;
  std::uint64_t cycles = 0;
  Vec3 com{};
  double distance_to_target_m = 0.0;
  int truth_face = -1;
  bool at_rest = false;
  int alive = 0;
  std::array<StrutView, topo::kRods> struts{};
  std::uint64_t missed_deadlines = 0;
  double bus_load_seen = 0.0;
};

struct ServerCounters {
  std::uint64_t frames_sent = 0;
  std::uint64_t frames_dropped = 0;  // by fault injection
  std::uint64_t send_failures = 0;   // the port refused them
  std::uint64_t frames_received = 0;
  std::uint64_t setpoints_applied = 0;
  std::uint64_t status_taken = 0;
  std::uint64_t status_not_taken = 0;  // forged or out of sequence (see status_tracker.hpp)
  std::uint64_t malformed = 0;         // an id the server listens to, but not a valid frame
  std::uint64_t bits_sent = 0;
  std::uint64_t bits_received = 0;
};

struct DeadlineStats {
  std::uint64_t missed_deadlines = 0;  // cycles that started more than one period late
  std::uint64_t skipped_cycles = 0;    // periods lost to them (their physics still ran)
  std::uint64_t max_late_us = 0;
};

struct ServerSummary {
  bool armed = false;
  bool all_alive_at_arm = false;
  double wait_for_boards_s = 0.0;  // from the first cycle to arming
  double run_time_s = 0.0;         // armed, wall time
  double sim_time_s = 0.0;         // simulated, since the first real-time cycle
  std::uint64_t cycles = 0;        // every cycle, armed or not
  std::uint64_t run_cycles = 0;    // armed cycles
  DeadlineStats deadlines;
  double progress_toward_goal_m = 0.0;
  double displacement_m = 0.0;
  double distance_to_target_m = 0.0;
  int targets_reached = 0;
  int flops = 0;
  Vec3 final_com{};
  RodContactStats rods{};  // over the whole run, settling included
  // Counted while the true face's three endcaps are exactly the contacts (stable for
  // agreement_settle_s): under a rolling pool the robot is seldom below the 1 cm/s of at_rest(),
  // so the strict variant, on a face AND at rest, counts far fewer cycles.
  AgreementStats agreement;
  AgreementStats agreement_at_rest;
  ServerCounters counters;
  double bus_load_seen = 0.0;  // server's frames + received setpoints/status, of 1 Mbit/s
  int alive = 0;
  int alive_min = 0;  // since armed
  std::array<StrutRecord, topo::kRods> struts{};
  std::vector<AliveEvent> alive_events;
  // Every stop, the recoveries and how the run ended, since armed: the lockstep runner's meter,
  // fed from the boards' status frames.
  RunFigures figures;
  // With CiA 402 drives: each drive bus's traffic, over the whole run.
  bool cia402 = false;
  std::array<DriveBusCounters, topo::kRods> drive_buses{};
  // From the first e-stop frame on the robot bus to each drive's first quick stop on its drive
  // bus, kernel receive times (ms; < 0: no quick stop seen). estop_heard: an e-stop was heard.
  bool estop_heard = false;
  std::array<double, topo::kRods * 4> quick_stop_latency_ms{};
  std::array<int, topo::kRods * 4> syncs_before_quick_stop{};  // drive_buses.hpp
  // Each drive's CiA 402 state at the end (fw::cia402::to_string).
  std::array<const char*, topo::kRods * 4> drive_states{};
  double wall_time_s = 0.0;  // from the first cycle to the last
};

class RobotServer {
 public:
  // Builds and settles the robot (settle_s of simulated time). Throws ConfigError /
  // std::runtime_error (trajectory file) with one line.
  RobotServer(hal::CanPort& port, const ServerOptions& options);
  ~RobotServer();
  RobotServer(const RobotServer&) = delete;
  RobotServer& operator=(const RobotServer&) = delete;

  // Sets the kernel filters: only setpoint and status frames wake the server. False when refused.
  bool init();
  // With options.cia402: the drive buses that move the motors (owned by the caller, outliving
  // the server). Before the first cycle.
  void set_drive_buses(DriveBuses* buses) { drive_buses_ = buses; }

  // One control cycle started at now_us (monotonic). catch_up_periods: control periods that the
  // real-time loop lost; their physics runs too, so simulated time keeps up with the wall.
  void cycle(std::uint64_t now_us, int catch_up_periods = 0);

  void set_deadlines(const DeadlineStats& d) { deadlines_ = d; }
  bool armed() const { return armed_; }
  bool done() const;
  ServerSnapshot snapshot() const;
  ServerSummary summary() const;
  const VirtualRobot& robot() const { return *robot_; }

 private:
  void receive(std::uint64_t now_us);
  void handle(const hal::CanFrame& frame, std::uint64_t now_us);
  void maybe_arm(std::uint64_t now_us);
  void measure();
  void step_physics(int periods);
  void send_frames(const fw::proto::GoalMsg& goal, std::uint64_t now_us);
  double run_time_s(std::uint64_t now_us) const;

  ServerPort port_;
  DriveBuses* drive_buses_ = nullptr;
  std::uint64_t estop_first_rx_us_ = 0;
  ServerOptions options_;
  std::unique_ptr<VirtualRobot> robot_;
  std::unique_ptr<TrajectoryLogger> trajectory_;
  std::optional<Navigator> navigator_;
  StatusTracker tracker_;
  AgreementMeter agreement_;
  AgreementMeter agreement_at_rest_;
  FiguresMeter figures_;
  Rng drop_rng_;

  std::uint64_t cycles_ = 0;
  std::uint64_t run_cycles_ = 0;
  std::uint64_t first_us_ = 0;
  std::uint64_t last_us_ = 0;
  std::uint64_t armed_us_ = 0;
  bool armed_ = false;
  bool all_alive_at_arm_ = false;
  int alive_min_ = topo::kRods;
  double sim_start_s_ = 0.0;
  Vec3 arm_com_{};
  int last_rest_face_ = -1;
  int flops_ = 0;

  int tension_every_ = 5;
  int goal_every_ = 10;
  int heartbeat_every_ = 100;
  std::array<std::uint8_t, topo::kRods> contact_seq_{};
  std::uint8_t heartbeat_seq_ = 0;

  ServerCounters counters_{};
  DeadlineStats deadlines_{};
  std::vector<hal::CanFrame> tx_;
};

}  // namespace sb::sim::hil
