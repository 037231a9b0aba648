#pragma once
// The virtual SUPERball: six rods, 24 motorised cables and 12 endcap contact sensors on a chosen
// terrain, stepped at a fixed physics step. Same config and seed give the same trajectory, bit
// for bit; simulated time never depends on wall time.
//
// Bullet and Eigen stay behind the pimpl, so consumers compile against this header only.
#include <cstdint>
#include <functional>
#include <memory>

#include "hal/endcap_sensor.hpp"
#include "hal/imu.hpp"
#include "sim_hal/config/sim_config.hpp"
#include "sim_hal/physics/rod_contact_stats.hpp"
#include "sim_hal/vec3.hpp"

namespace sb::sim {

// A muscle as the last physics step applied it (length and tension measured at its start).
struct CableState {
  double rest_length_m = 0.0;
  double length_m = 0.0;  // endcap centre to endcap centre
  double tension_N = 0.0;
  bool stalled = false;  // the motor wants to shorten but the tension is above stall
  bool stuck = false;    // fault: the motor ignores commands
  bool broken = false;   // fault: the cable carries nothing
};

class VirtualRobot {
 public:
  // Node speed below which at_rest() holds by default.
  static constexpr double kRestSpeedMps = 0.01;

  // Builds the world and places the robot as config.start says (validated; throws ConfigError).
  VirtualRobot(const SimConfig& config, std::uint64_t seed);
  ~VirtualRobot();
  VirtualRobot(VirtualRobot&&) noexcept;
  VirtualRobot& operator=(VirtualRobot&&) noexcept;

  // Puts the robot, undeformed and at rest, at (start.x_m, start.y_m) with `face` down onto the
  // terrain (its outward normal against the terrain normal there), turned yaw_rad about that
  // normal, and its lowest endcap start.drop_height_m clear of the terrain.
  // Does not change time, rest lengths or faults.
  void place(int face, double yaw_rad);

  // Target rest length of one muscle, clamped to [motor.min_rest_length_m, max]; the motor moves
  // toward it at its speed limit.
  void command_rest_length(int cable, double target_m);
  // A drive with its power stage off holds its cable by the gear only (Motor::unpowered); on by
  // default, and always on for the in-process drives.
  void set_motor_powered(int cable, bool powered);

  void step_physics();         // one physics_dt_s
  void step_control_period();  // the physics steps of one control period, then a sensor sample
  // Runs control periods until the robot has stayed at_rest() for kSettleQuiet_s, or max_time_s
  // of simulated time has passed; calls after_period (if given) after each control period.
  // Returns whether it settled.
  static constexpr double kSettleQuiet_s = 0.25;
  bool settle(double max_time_s, double speed_bound_mps = kRestSpeedMps,
              const std::function<void()>& after_period = nullptr);

  double time_s() const;
  std::uint64_t physics_steps() const;
  std::uint64_t time_us() const;

  CableState cable(int cable) const;
  // The last control-rate sample: bit n = endcap n in valid contact.
  std::uint16_t contact_bits() const;
  hal::ContactReading contact_reading(int node) const;
  // Mean normal force of endcap `node` over the last control period (ground truth, no noise).
  double contact_force_N(int node) const;

  // The virtual IMU at rod `rod`'s centre (config.imu, seeded from the robot's seed). Off until
  // enable_imus(), so that runs which read no IMU pay nothing for it; invalid until its first
  // sample after that.
  void enable_imus();
  const hal::Imu& imu(int rod) const;

  Vec3 node_position(int node) const;
  Vec3 node_velocity(int node) const;
  Vec3 com() const;
  // Ground truth: the face whose outward normal points most nearly into the ground (against the
  // terrain normal under the centre of mass).
  int face_down() const;
  // Best-fit rotation of the current node positions onto the nominal geometry (Kabsch):
  // node − centroid ≈ world_from_body() · nominal node.
  Mat3 world_from_body() const;
  bool at_rest(double speed_bound_mps = kRestSpeedMps) const;
  double terrain_height(double x_m, double y_m) const;
  Vec3 terrain_normal(double x_m, double y_m) const;

  // How close the rods came to each other since construction, sampled after every physics step.
  RodContactStats rod_contact_stats() const;

  const SimConfig& config() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sb::sim
