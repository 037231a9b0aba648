#include "sim_hal/hil/robot_server.hpp"

#include <algorithm>
#include <cmath>

#include "firmware/drives/cia402/cia402_profile.hpp"
#include "firmware/protocol/messages.hpp"
#include "firmware/topology/faces.hpp"
#include "firmware/topology/ownership.hpp"
#include "sim_hal/bus/frame_bits.hpp"
#include "sim_hal/canopen/virtual_cia402_drive.hpp"
#include "sim_hal/episode/trajectory_logger.hpp"
#include "sim_hal/episode/trajectory_meta.hpp"
#include "sim_hal/virtual_robot.hpp"

namespace sb::sim::hil {
namespace {

using fw::proto::message;
using fw::proto::MsgClass;
using fw::proto::MsgId;

// Its own stream, so that the dropped frames do not shift the robot's sensor noise.
constexpr auto kDropStream = static_cast<RngStream>(0x48494C);  // "HIL"
// Bounds one cycle's receive work; a flood beyond it waits for the next cycle.
constexpr int kMaxRxBatches = 8;
// The whole send batch may wait this long for room in the transmit queue.
constexpr std::uint32_t kSendBudget_us = 2000;

int every_cycles(MsgId id, double control_period_s) {
  const double period_s = message(id).period_ms * 1e-3;
  return std::max(1, static_cast<int>(std::lround(period_s / control_period_s)));
}

}  // namespace

RobotServer::RobotServer(hal::CanPort& port, const ServerOptions& options)
    : port_(port),
      options_(options),
      robot_(std::make_unique<VirtualRobot>(options.sim, options.seed)),
      navigator_(std::in_place, options.targets, options.reach_radius_m),
      tracker_(static_cast<std::uint64_t>(options.alive_timeout_s * 1e6)),
      agreement_(
          static_cast<int>(std::lround(options.agreement_settle_s * options.sim.control_rate_hz))),
      agreement_at_rest_(
          static_cast<int>(std::lround(options.agreement_settle_s * options.sim.control_rate_hz))),
      drop_rng_(options.seed, kDropStream) {
  robot_->settle(options.settle_s);
  sim_start_s_ = robot_->time_s();
  const double period_s = 1.0 / options.sim.control_rate_hz;
  tension_every_ = every_cycles(MsgId::kMuscleTension, period_s);
  goal_every_ = every_cycles(MsgId::kGoal, period_s);
  heartbeat_every_ = every_cycles(MsgId::kHeartbeat, period_s);
  if (!options.trajectory_csv.empty()) {
    trajectory_ = std::make_unique<TrajectoryLogger>(
        options.trajectory_csv, options.trajectory_rate_hz, options.sim.control_rate_hz, true);
    std::vector<std::array<double, 2>> targets;
    for (const Target& t : options.targets) targets.push_back({t.x_m, t.y_m});
    write_trajectory_meta(options.trajectory_csv, options.sim, targets, options.reach_radius_m,
                          sim_start_s_);
    const BoardTraces no_boards{};
    trajectory_->write_row(*robot_, &no_boards);
  }
  tx_.reserve(std::size_t{4} * topo::kRods);
  arm_com_ = robot_->com();
}

RobotServer::~RobotServer() = default;

bool RobotServer::init() {
  // With CiA 402 drives no setpoint frame is the server's, and the e-stop is watched to time the
  // drives' quick stop.
  const std::array<hal::CanFilter, 2> virtual_filters{{
      {fw::proto::make_can_id(MsgClass::kMuscleSetpoint, 0), fw::proto::kClassMask},
      {fw::proto::make_can_id(MsgClass::kStrutStatus, 0), fw::proto::kClassMask},
  }};
  const std::array<hal::CanFilter, 2> cia402_filters{{
      {fw::proto::make_can_id(MsgClass::kEstop, 0), fw::proto::kClassMask},
      {fw::proto::make_can_id(MsgClass::kStrutStatus, 0), fw::proto::kClassMask},
  }};
  return port_.port().set_filters(options_.cia402 ? cia402_filters : virtual_filters);
}

double RobotServer::run_time_s(std::uint64_t now_us) const {
  return armed_ && now_us > armed_us_ ? static_cast<double>(now_us - armed_us_) * 1e-6 : 0.0;
}

bool RobotServer::done() const {
  return armed_ && options_.duration_s > 0 && run_time_s(last_us_) >= options_.duration_s;
}

void RobotServer::handle(const hal::CanFrame& frame, std::uint64_t now_us) {
  ++counters_.frames_received;
  counters_.bits_received += static_cast<std::uint64_t>(can_frame_bits_on_wire(frame));
  switch (fw::proto::class_of(frame.id)) {
    case MsgClass::kMuscleSetpoint: {
      if (options_.cia402) return;  // the drive buses move the motors
      fw::proto::MuscleSetpointMsg m;
      if (!fw::proto::decode(frame, m)) {
        ++counters_.malformed;
        return;
      }
      for (int k = 0; k < topo::kMusclesPerStrut; ++k) {
        robot_->command_rest_length(topo::kStrutMuscles[m.strut][k], m.rest_length_m[k]);
      }
      ++counters_.setpoints_applied;
      return;
    }
    case MsgClass::kStrutStatus: {
      fw::proto::StrutStatusMsg m;
      if (!fw::proto::decode(frame, m)) {
        ++counters_.malformed;
        return;
      }
      if (tracker_.on_status(m, now_us)) {
        ++counters_.status_taken;
      } else {
        ++counters_.status_not_taken;
      }
      return;
    }
    case MsgClass::kEstop:
      if (estop_first_rx_us_ == 0 && drive_buses_ != nullptr) {
        estop_first_rx_us_ = std::max<std::uint64_t>(frame.timestamp_us, 1);
        drive_buses_->watch_quick_stop(estop_first_rx_us_);
      }
      return;
    default:
      return;  // the filters should not let it through; an unfiltered port might
  }
}

void RobotServer::receive(std::uint64_t now_us) {
  port_.drain(kMaxRxBatches, [&](const hal::CanFrame& frame) { handle(frame, now_us); });
}

void RobotServer::maybe_arm(std::uint64_t now_us) {
  if (armed_) return;
  const bool all = tracker_.alive_count() == topo::kRods;
  const double waited_s = static_cast<double>(now_us - first_us_) * 1e-6;
  if (!all && waited_s < options_.wait_boards_s) return;
  armed_ = true;
  all_alive_at_arm_ = all;
  armed_us_ = now_us;
  tracker_.arm();
  agreement_.reset();
  agreement_at_rest_.reset();
  // Progress counts from here: the boards could not roll before all six were on the bus.
  navigator_.emplace(options_.targets, options_.reach_radius_m);
  arm_com_ = robot_->com();
  figures_.start(0.0, arm_com_);
  alive_min_ = tracker_.alive_count();
}

void RobotServer::measure() {
  const int truth = robot_->face_down();
  const std::uint16_t contacts = robot_->contact_bits();
  const bool on_face = contacts == topo::face_node_mask(truth);
  if (armed_ && on_face) {
    if (last_rest_face_ >= 0 && truth != last_rest_face_) ++flops_;
    last_rest_face_ = truth;
  }
  std::array<int, topo::kRods> faces{};
  std::array<bool, topo::kRods> alive{};
  BoardReports reports{};
  for (int s = 0; s < topo::kRods; ++s) {
    const auto i = static_cast<std::size_t>(s);
    alive[i] = tracker_.alive(s);
    const fw::proto::StrutStatusMsg& last = tracker_.record(s).last;
    faces[i] = AgreementMeter::face_or_unknown(last.face);
    if (alive[i]) {
      reports[i] = {true, faces[i], recovery_or_none(last.recovery), last.recovery_gave_up};
    }
  }
  if (armed_) {
    const bool at_rest = robot_->at_rest();
    const int rest = AgreementMeter::rest_truth(truth, contacts, at_rest);
    agreement_.update(rest, faces, alive, contacts);
    agreement_at_rest_.update(at_rest ? rest : AgreementMeter::kUnknownFace, faces, alive,
                              contacts);
    // As in the lockstep runner: measured while there is a target to roll to.
    if (navigator_->targets_reached() < static_cast<int>(options_.targets.size())) {
      figures_.update(run_time_s(last_us_), rest, robot_->com(), reports);
    }
    alive_min_ = std::min(alive_min_, tracker_.alive_count());
  }
}

void RobotServer::step_physics(int periods) {
  for (int p = 0; p < periods; ++p) {
    robot_->step_control_period();
    if (trajectory_) {
      const ServerSnapshot view = snapshot();
      BoardTraces boards{};
      for (std::size_t i = 0; i < boards.size(); ++i) {
        const StrutView& v = view.struts[i];
        boards[i] = {
            v.alive,           v.face, v.flop_state, v.fault_word, static_cast<int>(v.recovery),
            v.recovery_gave_up};
      }
      trajectory_->record(*robot_, &boards);
    }
  }
}

void RobotServer::send_frames(const fw::proto::GoalMsg& goal, std::uint64_t /*now_us*/) {
  tx_.clear();
  hal::CanFrame f;
  for (int s = 0; s < topo::kRods; ++s) {
    const auto i = static_cast<std::size_t>(s);
    fw::proto::EndcapContactsMsg c;
    c.strut = s;
    const hal::ContactReading lo = robot_->contact_reading(2 * s);
    const hal::ContactReading hi = robot_->contact_reading(2 * s + 1);
    c.contact_lo = lo.in_contact;
    c.contact_hi = hi.in_contact;
    c.valid_lo = lo.valid;
    c.valid_hi = hi.valid;
    c.sequence = contact_seq_[i]++;
    if (fw::proto::encode(c, f)) tx_.push_back(f);
    if (options_.cia402) continue;  // the drives report on their own buses

    fw::proto::MuscleRestLengthMsg r;
    r.strut = s;
    for (int k = 0; k < topo::kMusclesPerStrut; ++k) {
      r.rest_length_m[k] =
          static_cast<float>(robot_->cable(topo::kStrutMuscles[s][k]).rest_length_m);
    }
    if (fw::proto::encode(r, f)) tx_.push_back(f);
  }
  if (!options_.cia402 && cycles_ % static_cast<std::uint64_t>(tension_every_) == 0) {
    for (int s = 0; s < topo::kRods; ++s) {
      fw::proto::MuscleTensionMsg t;
      t.strut = s;
      for (int k = 0; k < topo::kMusclesPerStrut; ++k) {
        t.tension_N[k] = static_cast<float>(robot_->cable(topo::kStrutMuscles[s][k]).tension_N);
      }
      if (fw::proto::encode(t, f)) tx_.push_back(f);
    }
  }
  if (cycles_ % static_cast<std::uint64_t>(goal_every_) == 0 && fw::proto::encode(goal, f)) {
    tx_.push_back(f);
  }
  if (cycles_ % static_cast<std::uint64_t>(heartbeat_every_) == 0) {
    const auto uptime_s = static_cast<std::uint32_t>((last_us_ - first_us_) / 1'000'000u);
    for (int node : {fw::proto::kNavigatorNode, fw::proto::kVirtualRobotNode}) {
      fw::proto::HeartbeatMsg h;
      h.node = node;
      h.state = fw::proto::NodeState::kRunning;
      h.sequence = heartbeat_seq_;
      h.uptime_s = uptime_s;
      if (fw::proto::encode(h, f)) tx_.push_back(f);
    }
    ++heartbeat_seq_;
  }

  if (options_.drop_probability > 0.0) {
    const auto kept = std::remove_if(tx_.begin(), tx_.end(), [this](const hal::CanFrame&) {
      return drop_rng_.chance(options_.drop_probability);
    });
    counters_.frames_dropped += static_cast<std::uint64_t>(tx_.end() - kept);
    tx_.erase(kept, tx_.end());
  }

  const SentFrames sent = port_.send(tx_, kSendBudget_us);
  counters_.frames_sent += sent.frames;
  counters_.send_failures += tx_.size() - sent.frames;
  counters_.bits_sent += sent.bits;
}

void RobotServer::cycle(std::uint64_t now_us, int catch_up_periods) {
  if (cycles_ == 0) first_us_ = now_us;
  last_us_ = now_us;
  receive(now_us);
  tracker_.update(now_us, run_time_s(now_us));
  maybe_arm(now_us);
  measure();
  if (drive_buses_ != nullptr) {
    drive_buses_->receive(now_us);
    drive_buses_->command(*robot_);
  }
  step_physics(1 + std::max(0, catch_up_periods));
  const fw::proto::GoalMsg goal = navigator_->update(robot_->com(), robot_->world_from_body());
  send_frames(goal, now_us);
  if (drive_buses_ != nullptr) {
    drive_buses_->measure(*robot_);
    drive_buses_->send(now_us, armed_ ? run_time_s(now_us) : -1.0);
  }
  ++cycles_;
  if (armed_) ++run_cycles_;
}

ServerSnapshot RobotServer::snapshot() const {
  ServerSnapshot s;
  s.armed = armed_;
  s.done = done();
  s.run_time_s = run_time_s(last_us_);
  s.cycles = cycles_;
  s.com = robot_->com();
  s.distance_to_target_m = navigator_->distance_to_target_m(s.com);
  s.truth_face = robot_->face_down();
  s.at_rest = robot_->at_rest();
  s.alive = tracker_.alive_count();
  for (int i = 0; i < topo::kRods; ++i) {
    const StrutRecord& r = tracker_.record(i);
    StrutView& v = s.struts[static_cast<std::size_t>(i)];
    v.alive = tracker_.alive(i);
    v.face = r.last.face < topo::kFaces ? r.last.face : -1;
    v.flop_state = r.last.flop_state != fw::proto::kUnknown8 ? r.last.flop_state : -1;
    v.fault_word = r.last.fault_word;
    v.recovery = recovery_or_none(r.last.recovery);
    v.recovery_gave_up = r.last.recovery_gave_up;
  }
  s.missed_deadlines = deadlines_.missed_deadlines;
  const double wall_s = static_cast<double>(last_us_ - first_us_) * 1e-6;
  s.bus_load_seen = wall_s > 0
                        ? static_cast<double>(counters_.bits_sent + counters_.bits_received) /
                              (kCanBitrate_bps * wall_s)
                        : 0.0;
  return s;
}

ServerSummary RobotServer::summary() const {
  ServerSummary s;
  s.armed = armed_;
  s.all_alive_at_arm = all_alive_at_arm_;
  s.wait_for_boards_s = static_cast<double>((armed_ ? armed_us_ : last_us_) - first_us_) * 1e-6;
  s.run_time_s = run_time_s(last_us_);
  s.sim_time_s = robot_->time_s() - sim_start_s_;
  s.cycles = cycles_;
  s.run_cycles = run_cycles_;
  s.deadlines = deadlines_;
  s.progress_toward_goal_m = navigator_->progress_m();
  s.final_com = robot_->com();
  s.rods = robot_->rod_contact_stats();
  s.displacement_m = std::hypot(s.final_com.x - arm_com_.x, s.final_com.y - arm_com_.y);
  s.distance_to_target_m = navigator_->distance_to_target_m(s.final_com);
  s.targets_reached = navigator_->targets_reached();
  s.flops = flops_;
  s.agreement = agreement_.stats();
  s.agreement_at_rest = agreement_at_rest_.stats();
  s.counters = counters_;
  s.bus_load_seen = snapshot().bus_load_seen;
  s.alive = tracker_.alive_count();
  s.alive_min = armed_ ? alive_min_ : s.alive;
  for (int i = 0; i < topo::kRods; ++i) s.struts[static_cast<std::size_t>(i)] = tracker_.record(i);
  s.alive_events = tracker_.events();
  s.figures = figures_.figures(s.targets_reached, static_cast<int>(options_.targets.size()));
  s.cia402 = options_.cia402;
  if (drive_buses_ != nullptr) {
    s.estop_heard = estop_first_rx_us_ != 0;
    for (int i = 0; i < topo::kRods; ++i) {
      s.drive_buses[static_cast<std::size_t>(i)] = drive_buses_->counters(i);
      for (int k = 0; k < 4; ++k) {
        const auto d = static_cast<std::size_t>(i * 4 + k);
        const std::uint64_t q = drive_buses_->quick_stop_rx_us(i, k);
        s.quick_stop_latency_ms[d] =
            q != 0 ? static_cast<double>(q - estop_first_rx_us_) * 1e-3 : -1.0;
        s.drive_states[d] = fw::cia402::to_string(drive_buses_->drive(i, k).state());
        s.syncs_before_quick_stop[d] = drive_buses_->syncs_before_quick_stop(i, k);
      }
    }
  }
  s.wall_time_s = static_cast<double>(last_us_ - first_us_) * 1e-6;
  return s;
}

}  // namespace sb::sim::hil
