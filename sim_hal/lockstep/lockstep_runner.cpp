#include "sim_hal/lockstep/lockstep_runner.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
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
// Longer than the boards' debounce (3 samples) plus the one-cycle bus latency: a board that is
// still wrong after this many cycles on one face has estimated the state wrongly. The HIL server
// waits the same 0.1 s.
constexpr int kRestCycles = 10;

}  // namespace

struct LockstepRunner::Impl {
  explicit Impl(const RunOptions& o)
      : options(o),
        robot(o.sim, o.seed),
        clock(robot),
        bus(kBusPorts, o.seed ^ 0x9E3779B97F4A7C15ull, o.bus_faults),
        navigator(o.targets, o.reach_radius_m),
        state_meter(kRestCycles) {
    for (int c = 0; c < topo::kCables; ++c) drives.emplace_back(robot, c);
    for (int n = 0; n < topo::kNodes; ++n) sensors.emplace_back(robot, n);
    robot.settle(o.settle_s);
    start_com = robot.com();
    for (int s = 0; s < topo::kRods; ++s) boot(s);
    const double period_s = 1.0 / o.sim.control_rate_hz;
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
    for (auto& node : nodes) {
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

    const int truth = robot.face_down();
    const bool on_face = robot.contact_bits() == topo::face_node_mask(truth);
    if (on_face) {
      if (last_rest_face >= 0 && truth != last_rest_face) ++flops;
      last_rest_face = truth;
    }
    // "At rest on a face": exactly that face's three endcaps touch the ground. Node speeds are not
    // used: a robot lying on a face still quivers under its motors, and the state is defined by
    // the contacts.
    std::array<int, topo::kRods> faces{};
    std::array<bool, topo::kRods> alive{};
    for (int s = 0; s < topo::kRods; ++s) {
      const auto i = static_cast<std::size_t>(s);
      alive[i] = nodes[i].has_value();
      faces[i] = alive[i] ? AgreementMeter::face_or_unknown(nodes[i]->telemetry().face.face)
                          : AgreementMeter::kUnknownFace;
    }
    state_meter.update(on_face ? truth : AgreementMeter::kUnknownFace, faces, alive);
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
    s.max_tension_N = max_tension_N;
    s.mean_tension_N = tension_samples > 0 ? tension_sum_N / tension_samples : 0.0;
    s.share_over_stall_tension =
        cycle > 0 ? static_cast<double>(over_stall_cycles) / static_cast<double>(cycle) : 0.0;
    s.rest_cycles = state_meter.stats().counted_cycles;
    s.state_accuracy = state_meter.stats().agreement();
    s.disagreement_cycles = disagreement_cycles;
    s.longest_disagreement_cycles = longest_disagreement;
    s.faults = faults;
    s.bus_frames = bus.stats().frames_sent;
    s.bus_load = InProcessBus::load(bus.stats().bits_on_wire, s.duration_s);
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
