// Derived quantities and validation of SimConfig.
#include "sim_hal/config/sim_config.hpp"

#include <cmath>
#include <sstream>

#include "firmware/topology/faces.hpp"

namespace sb::sim {

double SimConfig::nominal_cable_length_m() const {
  return rod.length_m * std::sqrt(3.0 / 8.0);
}

double SimConfig::initial_rest_length_m() const {
  return nominal_cable_length_m() - cable.pretension_N / cable.stiffness_N_per_m;
}

int SimConfig::physics_steps_per_control_period() const {
  return static_cast<int>(std::lround(1.0 / (control_rate_hz * physics_dt_s)));
}

int SimConfig::physics_steps_per_imu_sample() const {
  return static_cast<int>(std::lround(1.0 / (imu.output_rate_hz * physics_dt_s)));
}

double SimConfig::total_mass_kg() const {
  return topo::kRods * rod.mass_kg;
}

double RodConfig::inertia_across_kgm2() const {
  const double shaft_kg = (1.0 - endcap_mass_share) * mass_kg;
  const double endcaps_kg = endcap_mass_share * mass_kg;
  const double half_m = 0.5 * length_m;
  return shaft_kg * (3.0 * radius_m * radius_m + length_m * length_m) / 12.0 +
         endcaps_kg * half_m * half_m;
}

double SimConfig::critical_cable_damping_Ns_per_m() const {
  const double half_m = 0.5 * rod.length_m;
  const double end_kg = 1.0 / (1.0 / rod.mass_kg + half_m * half_m / rod.inertia_across_kgm2());
  return 2.0 * std::sqrt(cable.stiffness_N_per_m * 0.5 * end_kg);
}

int SimConfig::sensor_latency_periods() const {
  return static_cast<int>(std::lround(contact.latency_s * control_rate_hz));
}

namespace {

[[noreturn]] void fail(const std::string& key, const std::string& what, double got) {
  std::ostringstream out;
  out << key << ": " << what << " (got " << got << ")";
  throw ConfigError(out.str());
}

void positive(const std::string& key, double v) {
  if (!(v > 0.0) || !std::isfinite(v)) fail(key, "must be a finite number > 0", v);
}
void non_negative(const std::string& key, double v) {
  if (!(v >= 0.0) || !std::isfinite(v)) fail(key, "must be a finite number >= 0", v);
}
void finite(const std::string& key, double v) {
  if (!std::isfinite(v)) fail(key, "must be finite", v);
}
void probability(const std::string& key, double v) {
  if (!(v >= 0.0 && v <= 1.0)) fail(key, "must be a probability in [0, 1]", v);
}
void time_point(const std::string& key, double v) {
  non_negative(key, v);
}
// A randomisation range: min <= max, both inside [lo, hi].
void range(const std::string& key, const std::array<double, 2>& r, double lo, double hi) {
  if (!(r[0] >= lo && r[1] <= hi)) {
    fail(key, "must lie in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]",
         r[0] < lo ? r[0] : r[1]);
  }
  if (!(r[0] <= r[1])) fail(key, "must be [min, max] with min <= max", r[0]);
}
void cable_index(const std::string& key, int c) {
  if (c < 0 || c >= topo::kCables) fail(key, "must be a cable index in [0, 23]", c);
}

}  // namespace

void validate(const SimConfig& c) {
  positive("rod.length_m", c.rod.length_m);
  positive("rod.mass_kg", c.rod.mass_kg);
  positive("rod.radius_m", c.rod.radius_m);
  probability("rod.endcap_mass_share", c.rod.endcap_mass_share);
  // Parallel rods are L/2 apart: keep them from overlapping in the nominal pose.
  if (c.rod.radius_m >= c.rod.length_m / 4) {
    fail("rod.radius_m", "must be below rod.length_m / 4", c.rod.radius_m);
  }
  positive("cable.stiffness_N_per_m", c.cable.stiffness_N_per_m);
  non_negative("cable.damping_Ns_per_m", c.cable.damping_Ns_per_m);
  non_negative("cable.pretension_N", c.cable.pretension_N);
  positive("motor.speed_mps", c.motor.speed_mps);
  non_negative("motor.speed_scale", c.motor.speed_scale);
  positive("motor.min_rest_length_m", c.motor.min_rest_length_m);
  positive("motor.max_rest_length_m", c.motor.max_rest_length_m);
  if (c.motor.min_rest_length_m >= c.motor.max_rest_length_m) {
    fail("motor.min_rest_length_m", "must be below motor.max_rest_length_m",
         c.motor.min_rest_length_m);
  }
  positive("motor.stall_tension_N", c.motor.stall_tension_N);
  positive("motor.no_load_speed_mps", c.motor.no_load_speed_mps);
  // Checked against the stall only for the winch that uses it, so that the ideal motor's stall
  // can be raised alone (the "stall off" comparison) without touching the winch's keys.
  if (!std::isfinite(c.motor.holding_tension_N) ||
      (c.motor.model == MotorModel::kWinch &&
       c.motor.holding_tension_N < c.motor.stall_tension_N)) {
    fail("motor.holding_tension_N",
         "must be finite and, for the winch, at least motor.stall_tension_N",
         c.motor.holding_tension_N);
  }
  non_negative("motor.lag_time_constant_s", c.motor.lag_time_constant_s);
  const double l0 = c.initial_rest_length_m();
  if (l0 < c.motor.min_rest_length_m || l0 > c.motor.max_rest_length_m) {
    fail("cable.pretension_N",
         "gives an initial rest length outside [motor.min_rest_length_m, "
         "motor.max_rest_length_m]",
         c.cable.pretension_N);
  }

  non_negative("contact.friction", c.contact.friction);
  probability("contact.restitution", c.contact.restitution);
  non_negative("contact.sensor_threshold_N", c.contact.sensor_threshold_N);
  probability("contact.noise_flip_probability", c.contact.noise_flip_probability);
  probability("contact.dropout_probability", c.contact.dropout_probability);
  non_negative("contact.force_noise_N", c.contact.force_noise_N);
  non_negative("contact.latency_s", c.contact.latency_s);

  positive("imu.output_rate_hz", c.imu.output_rate_hz);
  non_negative("imu.accel_noise_density_mps2_per_sqrt_hz",
               c.imu.accel_noise_density_mps2_per_sqrt_hz);
  non_negative("imu.rate_noise_density_radps_per_sqrt_hz",
               c.imu.rate_noise_density_radps_per_sqrt_hz);
  non_negative("imu.accel_bias_mps2", c.imu.accel_bias_mps2);
  non_negative("imu.rate_bias_radps", c.imu.rate_bias_radps);
  non_negative("imu.accel_bias_walk_mps2_per_sqrt_s", c.imu.accel_bias_walk_mps2_per_sqrt_s);
  non_negative("imu.rate_bias_walk_radps_per_sqrt_s", c.imu.rate_bias_walk_radps_per_sqrt_s);
  positive("imu.accel_range_mps2", c.imu.accel_range_mps2);
  positive("imu.rate_range_radps", c.imu.rate_range_radps);

  const RandomiseConfig& r = c.randomise;
  const double kHuge = 1e9;
  range("randomise.damping_Ns_per_m", r.damping_Ns_per_m, 0.0, kHuge);
  range("randomise.stiffness_N_per_m", r.stiffness_N_per_m, 1e-9, kHuge);
  range("randomise.endcap_mass_share", r.endcap_mass_share, 0.0, 1.0);
  range("randomise.friction", r.friction, 0.0, kHuge);
  range("randomise.sensor_noise_scale", r.sensor_noise_scale, 0.0, kHuge);
  probability("randomise.winch_probability", r.winch_probability);

  // Steeper than 100 % is a wall, not terrain the robot is meant to roll on.
  non_negative("terrain.grade", c.terrain.grade);
  if (c.terrain.grade > 1.0)
    fail("terrain.grade", "must be at most 1 (45 degrees)", c.terrain.grade);
  finite("terrain.incline_direction_rad", c.terrain.incline_direction_rad);
  const HillsConfig& h = c.terrain.hills;
  non_negative("terrain.hills.max_grade", h.max_grade);
  if (h.max_grade > 1.0) fail("terrain.hills.max_grade", "must be at most 1", h.max_grade);
  positive("terrain.hills.grid_m", h.grid_m);
  positive("terrain.hills.feature_size_m", h.feature_size_m);
  if (h.feature_size_m < 2 * h.grid_m) {
    fail("terrain.hills.feature_size_m", "must be at least 2 * terrain.hills.grid_m",
         h.feature_size_m);
  }
  positive("terrain.hills.extent_m", h.extent_m);
  // Every hill must fit inside the field with room to spare, so that its border stays at 0.
  if (h.extent_m < 4 * h.feature_size_m) {
    fail("terrain.hills.extent_m", "must be at least 4 * terrain.hills.feature_size_m", h.extent_m);
  }
  if (h.extent_m / h.grid_m > 4096) {
    fail("terrain.hills.extent_m", "needs more than 4096 samples per side at this grid_m",
         h.extent_m);
  }

  for (std::size_t i = 0; i < c.faults.impulses.size(); ++i) {
    const std::string key = "faults.impulses[" + std::to_string(i) + "]";
    time_point(key + ".time_s", c.faults.impulses[i].time_s);
    for (double v : c.faults.impulses[i].impulse_Ns) finite(key + ".impulse_Ns", v);
  }
  for (std::size_t i = 0; i < c.faults.stuck_motors.size(); ++i) {
    const std::string key = "faults.stuck_motors[" + std::to_string(i) + "]";
    cable_index(key + ".cable", c.faults.stuck_motors[i].cable);
    time_point(key + ".time_s", c.faults.stuck_motors[i].time_s);
  }
  for (std::size_t i = 0; i < c.faults.broken_cables.size(); ++i) {
    const std::string key = "faults.broken_cables[" + std::to_string(i) + "]";
    cable_index(key + ".cable", c.faults.broken_cables[i].cable);
    time_point(key + ".time_s", c.faults.broken_cables[i].time_s);
  }

  if (c.start.face_down < 0 || c.start.face_down >= topo::kFaces) {
    fail("start.face_down", "must be a face index in [0, 19]", c.start.face_down);
  }
  finite("start.yaw_rad", c.start.yaw_rad);
  non_negative("start.drop_height_m", c.start.drop_height_m);
  finite("start.x_m", c.start.x_m);
  finite("start.y_m", c.start.y_m);

  positive("control_rate_hz", c.control_rate_hz);
  positive("physics_dt_s", c.physics_dt_s);
  if (c.physics_dt_s > 0.005) {
    fail("physics_dt_s", "must be at most 0.005 s for the cables to stay stable", c.physics_dt_s);
  }
  const double steps = 1.0 / (c.control_rate_hz * c.physics_dt_s);
  if (steps < 1.0 || std::abs(steps - std::round(steps)) > 1e-9 * steps) {
    fail("physics_dt_s", "must divide the control period 1/control_rate_hz", c.physics_dt_s);
  }
  const double imu_steps = 1.0 / (c.imu.output_rate_hz * c.physics_dt_s);
  if (imu_steps < 1.0 || std::abs(imu_steps - std::round(imu_steps)) > 1e-9 * imu_steps) {
    fail("imu.output_rate_hz", "must divide the physics rate 1/physics_dt_s", c.imu.output_rate_hz);
  }
  non_negative("gravity_mps2", c.gravity_mps2);
  const double latency_periods = c.contact.latency_s * c.control_rate_hz;
  if (std::abs(latency_periods - std::round(latency_periods)) > 1e-6 ||
      latency_periods > kMaxSensorLatencyPeriods + 1e-6) {
    fail("contact.latency_s", "must be a whole number of control periods, at most 32",
         c.contact.latency_s);
  }
  if (c.solver_iterations < 1 || c.solver_iterations > 1000) {
    fail("solver_iterations", "must be in [1, 1000]", c.solver_iterations);
  }
}

std::string_view terrain_kind_name(TerrainKind kind) {
  switch (kind) {
    case TerrainKind::kFlat:
      return "flat";
    case TerrainKind::kIncline:
      return "incline";
    case TerrainKind::kHills:
      return "hills";
  }
  return "flat";
}

std::string_view motor_model_name(MotorModel model) {
  switch (model) {
    case MotorModel::kIdeal:
      return "ideal";
    case MotorModel::kWinch:
      return "winch";
  }
  return "ideal";
}

}  // namespace sb::sim
