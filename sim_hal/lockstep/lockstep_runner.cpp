#include "sim_hal/lockstep/lockstep_runner.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <optional>
#include <random>
#include <stdexcept>

#include "firmware/strut_node.hpp"
#include "firmware/topology/faces.hpp"
#include "firmware/topology/ownership.hpp"
#include "sim_hal/lockstep/agreement_meter.hpp"
#include "sim_hal/lockstep/virtual_hardware.hpp"
#include "sim_hal/virtual_robot.hpp"

namespace sb::sim {
namespace {

constexpr int kNavigatorPort = topo::kRods;
constexpr int kBusPorts = topo::kRods + 1;
// The jitter's own stream, so that turning it on does not shift the bus faults' draws.
constexpr std::uint64_t kJitterStream = 0x4A4954544552ull;  // "JITTER"

}  // namespace

struct LockstepRunner::Impl {
  explicit Impl(const RunOptions& o)
      : options(o),
        robot(o.sim, o.seed),
        clock(robot),
        bus(kBusPorts, o.seed ^ 0x9E3779B97F4A7C15ull, o.bus_faults,
            o.jitter.board_phases ? BusTiming::kAtSend : BusTiming::kNextCycle),
        navigator(o.targets, o.reach_radius_m),
        state_meter(static_cast<int>(std::lround(kAgreementSettle_s * o.sim.control_rate_hz))),
        jitter_rng(o.seed ^ kJitterStream) {
    for (int c = 0; c < topo::kCables; ++c) drives.emplace_back(robot, c);
    for (int n = 0; n < topo::kNodes; ++n) sensors.emplace_back(robot, n);
    robot.settle(o.settle_s);
    start_com = robot.com();
    figures.start(0.0, start_com);
    for (int s = 0; s < topo::kRods; ++s) boot(s);
    const double period_s = 1.0 / o.sim.control_rate_hz;
    std::iota(step_order.begin(), step_order.end(), 0);
    if (o.jitter.board_phases) {
      std::uniform_real_distribution<double> phase(0.0, period_s);
      for (double& p : phase_s) p = phase(jitter_rng);
    }
    total_cycles = static_cast<std::uint64_t>(std::llround(o.duration_s / period_s));
    goal_every_cycles = std::max<std::uint64_t>(
        1, static_cast<std::uint64_t>(std::llround(
               fw::proto::message(fw::proto::MsgId::kGoal).period_ms * 1e-3 / period_s)));
  }

  void boot(int strut) {
    fw::StrutHardware hw{bus.port(strut), clock, {}, {}, stores[static_cast<std::size_t>(strut)]};
    for (int k = 0; k < topo::kMusclesPerStrut; ++k) {
      hw.drives[k] = &drives[static_cast<std::size_t>(topo::kStrutMuscles[strut][k])];
    }
    hw.endcaps[0] = &sensors[topo::endcap_node(strut, 0)];
    hw.endcaps[1] = &sensors[topo::endcap_node(strut, 1)];
    bus.port(strut).set_attached(true);
    nodes[static_cast<std::size_t>(strut)].emplace(strut, hw, options.pool, options.firmware);
    nodes[static_cast<std::size_t>(strut)]->init();
  }

  // A dead board's drives stop where they are: their rest lengths hold.
  void kill(int strut) {
    nodes[static_cast<std::size_t>(strut)].reset();
    bus.port(strut).set_attached(false);
    for (int cable : topo::kStrutMuscles[strut]) {
      robot.command_rest_length(cable, robot.cable(cable).rest_length_m);
    }
  }

  void apply_kills(double t_s) {
    for (const BoardKill& k : options.kills) {
      const bool running = nodes[static_cast<std::size_t>(k.strut)].has_value();
      if (running && t_s >= k.time_s && (k.restart_time_s < 0 || t_s < k.restart_time_s)) {
        kill(k.strut);
      } else if (!running && k.restart_time_s >= 0 && t_s >= k.restart_time_s) {
        boot(k.strut);
      }
    }
  }

  void step_cycle() {
    const double t_s = static_cast<double>(cycle) / options.sim.control_rate_hz;
    apply_kills(t_s);
    bus.deliver(robot.time_us());
    if (options.jitter.board_phases) order_by_phase();
    for (int s : step_order) {
      auto& node = nodes[static_cast<std::size_t>(s)];
      if (node) node->step();
    }
    const Vec3 com = robot.com();
    navigator.track(com);
    if (cycle % goal_every_cycles == 0) {
      hal::CanFrame frame;
      if (fw::proto::encode(navigator.goal(com, robot.world_from_body()), frame)) {
        bus.port(kNavigatorPort).send(frame, 0);
      }
    }
    robot.step_control_period();
    ++cycle;
    measure();
  }

  // This cycle's phases: each board's own, moved by the wobble and kept inside the cycle.
  void order_by_phase() {
    const double period_s = 1.0 / options.sim.control_rate_hz;
    const double w = options.jitter.phase_wobble_s;
    std::uniform_real_distribution<double> wobble(-w, w);
    std::array<double, topo::kRods> now_s{};
    for (std::size_t i = 0; i < now_s.size(); ++i) {
      now_s[i] = std::clamp(phase_s[i] + (w > 0.0 ? wobble(jitter_rng) : 0.0), 0.0, period_s);
    }
    std::iota(step_order.begin(), step_order.end(), 0);
    std::stable_sort(step_order.begin(), step_order.end(), [&](int a, int b) {
      return now_s[static_cast<std::size_t>(a)] < now_s[static_cast<std::size_t>(b)];
    });
  }

  void measure() {
    double cycle_max_N = 0.0;
    for (int c = 0; c < topo::kCables; ++c) {
      const double t = robot.cable(c).tension_N;
      tension_sum_N += t;
      cycle_max_N = std::max(cycle_max_N, t);
    }
    max_tension_N = std::max(max_tension_N, cycle_max_N);
    tension_samples += topo::kCables;
    over_stall_cycles += cycle_max_N > options.sim.motor.stall_tension_N ? 1 : 0;

    std::optional<int> agreed;
    bool agree = true;
    for (const auto& node : nodes) {
      if (!node) continue;
      const int face = node->telemetry().face.face;
      faults |= node->telemetry().fault_word;
      if (!agreed) {
        agreed = face;
      } else if (*agreed != face) {
        agree = false;
      }
    }
    if (agree) {
      disagreement_run = 0;
    } else {
      ++disagreement_cycles;
      longest_disagreement = std::max(longest_disagreement, ++disagreement_run);
    }

    // "At rest on a face": exactly that face's three endcaps touch the ground. Node speeds are not
    // used there: a robot lying on a face still quivers under its motors, and the state is defined
    // by the contacts. A rest on contacts that are no face needs the robot still.
    const int truth = robot.face_down();
    const std::uint16_t contacts = robot.contact_bits();
    const bool on_face = contacts == topo::face_node_mask(truth);
    const int rest = AgreementMeter::rest_truth(truth, contacts, !on_face && robot.at_rest());
    if (on_face) {
      if (last_rest_face >= 0 && truth != last_rest_face) ++flops;
      last_rest_face = truth;
    }
    std::array<int, topo::kRods> faces{};
    std::array<bool, topo::kRods> alive{};
    BoardReports reports{};
    for (int s = 0; s < topo::kRods; ++s) {
      const auto i = static_cast<std::size_t>(s);
      alive[i] = nodes[i].has_value();
      faces[i] = alive[i] ? AgreementMeter::face_or_unknown(nodes[i]->telemetry().face.face)
                          : AgreementMeter::kUnknownFace;
      if (alive[i]) {
        const fw::StrutTelemetry& t = nodes[i]->telemetry();
        reports[i] = {true, faces[i], t.recovery, t.recovery_gave_up};
      }
    }
    state_meter.update(rest, faces, alive, contacts);
    // Measured while there is a target to roll to: a robot holding at its last one is not stopped.
    if (navigator.targets_reached() < static_cast<int>(options.targets.size())) {
      figures.update(static_cast<double>(cycle) / options.sim.control_rate_hz, rest, robot.com(),
                     reports);
    }
  }

  RunSummary summary() const {
    RunSummary s;
    s.cycles = cycle;
    s.duration_s = static_cast<double>(cycle) / options.sim.control_rate_hz;
    s.progress_toward_goal_m = navigator.progress_m();
    s.speed_toward_goal_m_per_min =
        s.duration_s > 0 ? s.progress_toward_goal_m / (s.duration_s / 60.0) : 0.0;
    const Vec3 com = robot.com();
    s.final_x_m = com.x;
    s.final_y_m = com.y;
    s.displacement_m = std::hypot(com.x - start_com.x, com.y - start_com.y);
    s.targets_reached = navigator.targets_reached();
    s.flops = flops;
    const RodContactStats rods = robot.rod_contact_stats();
    s.rod_contacts = rods.contacts;
    s.min_rod_clearance_m = rods.min_clearance_m;
    s.max_tension_N = max_tension_N;
    s.mean_tension_N = tension_samples > 0 ? tension_sum_N / tension_samples : 0.0;
    s.share_over_stall_tension =
        cycle > 0 ? static_cast<double>(over_stall_cycles) / static_cast<double>(cycle) : 0.0;
    s.rest_cycles = state_meter.stats().counted_cycles;
    s.faceless_rest_cycles = state_meter.stats().faceless_rest_cycles;
    s.state_accuracy = state_meter.stats().agreement();
    s.disagreement_cycles = disagreement_cycles;
    s.longest_disagreement_cycles = longest_disagreement;
    s.faults = faults;
    s.bus_frames = bus.stats().frames_sent;
    s.bus_load = InProcessBus::load(bus.stats().bits_on_wire, s.duration_s);
    s.figures = figures.figures(s.targets_reached, static_cast<int>(options.targets.size()));
    return s;
  }

  RunOptions options;
  VirtualRobot robot;
  SimClock clock;
  InProcessBus bus;
  Navigator navigator;
  std::vector<VirtualMuscleDrive> drives;
  std::vector<VirtualEndcapSensor> sensors;
  std::array<MemoryPolicyStore, topo::kRods> stores{};
  std::array<std::optional<fw::StrutNode>, topo::kRods> nodes{};

  Vec3 start_com{};
  std::uint64_t cycle = 0;
  std::uint64_t total_cycles = 0;
  std::uint64_t goal_every_cycles = 10;

  double tension_sum_N = 0.0;
  double max_tension_N = 0.0;
  double tension_samples = 0.0;
  std::uint64_t over_stall_cycles = 0;
  AgreementMeter state_meter;
  FiguresMeter figures;
  std::mt19937_64 jitter_rng;
  std::array<double, topo::kRods> phase_s{};
  std::array<int, topo::kRods> step_order{};
  std::uint64_t disagreement_cycles = 0;
  int disagreement_run = 0;
  int longest_disagreement = 0;
  int flops = 0;
  int last_rest_face = -1;
  std::uint8_t faults = 0;
};

LockstepRunner::LockstepRunner(const RunOptions& options)
    : impl_(std::make_unique<Impl>(options)) {}
LockstepRunner::~LockstepRunner() = default;

void LockstepRunner::step_cycle() {
  impl_->step_cycle();
}
bool LockstepRunner::done() const {
  return impl_->cycle >= impl_->total_cycles;
}
double LockstepRunner::control_time_s() const {
  return static_cast<double>(impl_->cycle) / impl_->options.sim.control_rate_hz;
}
RunSummary LockstepRunner::summary() const {
  return impl_->summary();
}
const VirtualRobot& LockstepRunner::robot() const {
  return impl_->robot;
}
VirtualRobot& LockstepRunner::robot() {
  return impl_->robot;
}
const fw::StrutNode& LockstepRunner::node(int strut) const {
  const auto& n = impl_->nodes.at(static_cast<std::size_t>(strut));
  if (!n) throw std::logic_error("board " + std::to_string(strut) + " is not running");
  return *n;
}
bool LockstepRunner::board_running(int strut) const {
  return impl_->nodes.at(static_cast<std::size_t>(strut)).has_value();
}
const Navigator& LockstepRunner::navigator() const {
  return impl_->navigator;
}
InProcessBus& LockstepRunner::bus() {
  return impl_->bus;
}

void apply_jitter(RunOptions& options) {
  options.jitter.board_phases = true;
  if (options.bus_faults.late_probability <= 0.0) {
    options.bus_faults.late_probability = kJitterLateShare;
  }
}

RunSummary run_closed_loop(const RunOptions& options,
                           const std::function<void(const LockstepRunner&)>& on_cycle) {
  LockstepRunner runner(options);
  while (!runner.done()) {
    runner.step_cycle();
    if (on_cycle) on_cycle(runner);
  }
  return runner.summary();
}

}  // namespace sb::sim
