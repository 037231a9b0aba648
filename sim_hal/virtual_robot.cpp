#include "sim_hal/virtual_robot.hpp"

#include <algorithm>
#include <cmath>

#include "sim_hal/physics/cable_network.hpp"
#include "sim_hal/physics/fault_schedule.hpp"
#include "sim_hal/physics/pose.hpp"
#include "sim_hal/physics/rod_clearance.hpp"
#include "sim_hal/physics/rod_world.hpp"
#include "sim_hal/sensing/contact_sensors.hpp"
#include "sim_hal/sensing/virtual_imu.hpp"
#include "sim_hal/terrain/terrain.hpp"

namespace sb::sim {

namespace {

const SimConfig& validated(const SimConfig& config) {
  validate(config);
  return config;
}

}  // namespace

struct VirtualRobot::Impl {
  Impl(const SimConfig& c, std::uint64_t seed)
      : config(validated(c)),
        terrain(config.terrain),
        world(config, terrain),
        cables(config),
        sensors(config, seed),
        imus(config, seed),
        faults(config.faults, config.physics_dt_s),
        nominal(nominal_nodes_m(config.rod.length_m)),
        rod_clearance(config.rod.radius_m),
        steps_per_period(config.physics_steps_per_control_period()) {}

  void handle_fault(const FaultEvent& e) {
    switch (e.kind) {
      case FaultEvent::Kind::kImpulse:
        world.add_velocity((1.0 / config.total_mass_kg()) * e.impulse_Ns);
        world.read_nodes(nodes);
        break;
      case FaultEvent::Kind::kStuckMotor:
        cables.stick_motor(e.cable);
        break;
      case FaultEvent::Kind::kBrokenCable:
        cables.break_cable(e.cable);
        break;
    }
  }

  // Faults due by now take effect now, so that at time_s() >= t a fault at t is visible.
  void apply_due_faults() {
    faults.handle_due(static_cast<std::int64_t>(steps),
                      [this](const FaultEvent& e) { handle_fault(e); });
  }

  void step() {
    cables.step_motors(config.physics_dt_s);
    cables.compute_forces(nodes, forces);
    world.apply_node_forces(forces);
    world.step();
    world.for_each_ground_contact([this](int node, double normal_force_N, double from_node_m) {
      sensors.add_force(node, normal_force_N, from_node_m);
    });
    sensors.end_physics_step();
    ++steps;
    world.read_nodes(nodes);
    if (imus_enabled) {
      world.read_rod_motion(rod_motion);
      imus.after_physics_step(rod_motion, time_us());
    }
    rod_clearance.sample(nodes);
    apply_due_faults();
  }

  std::uint64_t time_us() const {
    return static_cast<std::uint64_t>(
        std::llround(static_cast<double>(steps) * config.physics_dt_s * 1e6));
  }

  SimConfig config;
  Terrain terrain;
  RodWorld world;
  CableNetwork cables;
  ContactSensors sensors;
  VirtualImus imus;
  bool imus_enabled = false;
  RodMotions rod_motion{};
  FaultSchedule faults;
  NodePositions nominal;
  RodClearanceMonitor rod_clearance;
  int steps_per_period;
  std::uint64_t steps = 0;
  NodeStates nodes;  // after the last step
  NodeForces forces{};
};

VirtualRobot::VirtualRobot(const SimConfig& config, std::uint64_t seed)
    : impl_(std::make_unique<Impl>(config, seed)) {
  place(impl_->config.start.face_down, impl_->config.start.yaw_rad);
  impl_->apply_due_faults();
}

VirtualRobot::~VirtualRobot() = default;
VirtualRobot::VirtualRobot(VirtualRobot&&) noexcept = default;
VirtualRobot& VirtualRobot::operator=(VirtualRobot&&) noexcept = default;

void VirtualRobot::place(int face, double yaw_rad) {
  Impl& s = *impl_;
  const StartConfig& start = s.config.start;
  // Face down onto the ground under the start point, so that its three endcaps land together.
  const Mat3 rotation = face_down_rotation(face, yaw_rad, s.terrain.normal(start.x_m, start.y_m));
  // Lift until every endcap sphere clears the local tangent plane under it by the drop height;
  // exact on planes, and on hills as long as the surface is smooth at the endcap's scale.
  double lift_m = -1e300;
  for (const Vec3& p : s.nominal) {
    const Vec3 q = rotation * p;
    const double x = q.x + start.x_m;
    const double y = q.y + start.y_m;
    const double nz = s.terrain.normal(x, y).z;
    lift_m = std::max(lift_m, (start.drop_height_m + s.config.rod.radius_m) / nz - q.z +
                                  s.terrain.height_m(x, y));
  }
  s.world.set_pose(rotation, {start.x_m, start.y_m, lift_m});
  s.world.read_nodes(s.nodes);
}

void VirtualRobot::command_rest_length(int cable, double target_m) {
  impl_->cables.command(cable, target_m);
}

void VirtualRobot::set_motor_powered(int cable, bool powered) {
  impl_->cables.set_powered(cable, powered);
}

void VirtualRobot::step_physics() {
  impl_->step();
}

void VirtualRobot::step_control_period() {
  for (int k = 0; k < impl_->steps_per_period; ++k) impl_->step();
  impl_->sensors.sample(impl_->time_us());
}

bool VirtualRobot::settle(double max_time_s, double speed_bound_mps,
                          const std::function<void()>& after_period) {
  // At release the robot is at rest too; it has settled once it stays at rest for a while.
  const double period_s = 1.0 / impl_->config.control_rate_hz;
  const double end_s = time_s() + max_time_s;
  double quiet_s = 0.0;
  while (time_s() < end_s) {
    step_control_period();
    if (after_period) after_period();
    quiet_s = at_rest(speed_bound_mps) ? quiet_s + period_s : 0.0;
    if (quiet_s >= kSettleQuiet_s - 1e-9) return true;
  }
  return false;
}

double VirtualRobot::time_s() const {
  return static_cast<double>(impl_->steps) * impl_->config.physics_dt_s;
}
std::uint64_t VirtualRobot::physics_steps() const {
  return impl_->steps;
}
std::uint64_t VirtualRobot::time_us() const {
  return impl_->time_us();
}

CableState VirtualRobot::cable(int cable) const {
  const Muscle& m = impl_->cables.muscle(cable);
  return {m.motor.rest_length_m, m.length_m, m.tension_N, m.motor.stalled, m.motor.stuck, m.broken};
}

std::uint16_t VirtualRobot::contact_bits() const {
  return impl_->sensors.bits();
}
hal::ContactReading VirtualRobot::contact_reading(int node) const {
  return impl_->sensors.reading(node);
}
double VirtualRobot::contact_force_N(int node) const {
  return impl_->sensors.mean_force_N(node);
}

void VirtualRobot::enable_imus() {
  impl_->imus_enabled = true;
}
const hal::Imu& VirtualRobot::imu(int rod) const {
  return impl_->imus.imu(rod);
}

Vec3 VirtualRobot::node_position(int node) const {
  return impl_->nodes.position_m[node];
}
Vec3 VirtualRobot::node_velocity(int node) const {
  return impl_->nodes.velocity_mps[node];
}
Vec3 VirtualRobot::com() const {
  return impl_->world.centre_of_mass_m();
}

int VirtualRobot::face_down() const {
  const Vec3 c = com();
  const Vec3 up = impl_->terrain.normal(c.x, c.y);
  return face_most_along(impl_->nodes.position_m, -1.0 * up);
}

Mat3 VirtualRobot::world_from_body() const {
  return best_fit_rotation(impl_->nodes.position_m, impl_->nominal);
}

bool VirtualRobot::at_rest(double speed_bound_mps) const {
  return std::all_of(impl_->nodes.velocity_mps.begin(), impl_->nodes.velocity_mps.end(),
                     [&](Vec3 v) { return norm(v) < speed_bound_mps; });
}

double VirtualRobot::terrain_height(double x_m, double y_m) const {
  return impl_->terrain.height_m(x_m, y_m);
}
Vec3 VirtualRobot::terrain_normal(double x_m, double y_m) const {
  return impl_->terrain.normal(x_m, y_m);
}

RodContactStats VirtualRobot::rod_contact_stats() const {
  return impl_->rod_clearance.stats();
}

const SimConfig& VirtualRobot::config() const {
  return impl_->config;
}

}  // namespace sb::sim
