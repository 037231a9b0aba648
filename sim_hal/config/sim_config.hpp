#pragma once
// Everything physical about the virtual SUPERball, in one place. The defaults are the design
// brief's table (paper §VI, NTRT where the paper is silent); sim_hal/config/default.json is the
// same set written out, and a test keeps the two equal.
#include <array>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "hal/muscle_drive.hpp"

namespace sb::sim {

// Simulated seconds the robot settles on its start face before the boards start (lockstep runs,
// training episodes and the HIL server alike).
inline constexpr double kStartSettle_s = 2.0;

// Thrown for any invalid configuration; what() starts with the offending key, e.g.
// "motor.speed_mps: must be > 0 (got -1)".
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct RodConfig {
  double length_m = 1.5;    // paper §VI
  double mass_kg = 3.0;     // paper §VI: the whole strut, endcaps included
  double radius_m = 0.031;  // NTRT SuperBallModel; also the endcap radius (capsule ends)
  // Share of mass_kg carried as two point masses at the endcap nodes (half each); the rest is a
  // uniform solid cylinder. Real struts carry motors and electronics in the endcaps; 0 keeps the
  // uniform rod. Sets the rods' inertia (RodConfig::inertia_across_kgm2) and so the damping below.
  double endcap_mass_share = 0.0;

  // Moment of inertia about an axis across the rod through its centre.
  double inertia_across_kgm2() const;
};

struct CableConfig {
  double stiffness_N_per_m = 3000.0;  // paper §VI
  // NTRT used 200 N·s/m, which makes a single cable ~3x overdamped on these rods. The default is
  // critical damping of the stiffest single-cable mode: a cable between two rod ends, each moving
  // across its rod. An end pushed across the rod moves with effective mass
  // m_e = 1 / (1/m + (L/2)²/I) (I = inertia_across_kgm2): m/4 for the uniform rod, so the pair's
  // reduced mass is m/8 = 0.375 kg and c = 2·sqrt(k·m_e/2) = 2·sqrt(3000·0.375) ≈ 67 N·s/m.
  // With rod.endcap_mass_share s the end is heavier: m_e = m(1+2s)/(4+2s) (point masses m·s/2 at
  // ±L/2, rod radius neglected), e.g. s = 0.5: m_e = 0.4 m, c = 2·sqrt(3000·0.6) ≈ 85 N·s/m.
  // SimConfig::critical_cable_damping_Ns_per_m() computes it; the default stays 67 for s = 0.
  // Set 200 to reproduce NTRT.
  double damping_Ns_per_m = 67.0;
  // Tension of every cable in the nominal (unloaded) icosahedron. The initial rest length is
  // derived from it, not configured: L0 = L·sqrt(3/8) − pretension/stiffness (≈ 0.902 m).
  double pretension_N = 50.0;
};

enum class MotorModel : std::uint8_t {
  kIdeal,  // full commanded speed up to the stall tension, then a dead stop; holds any load
  kWinch,  // linear torque-speed curve, back-driven above the holding tension, optional lag
};

struct MotorConfig {
  // "ideal" stays the default so the committed pools keep the model they were trained on.
  MotorModel model = MotorModel::kIdeal;
  double speed_mps = 0.2;  // rest-length rate limit; paper §VI trains at 0.2, also runs 0.3, 0.02
  double speed_scale = 1.0;  // global fault knob: every motor runs at speed_mps·speed_scale
  double min_rest_length_m = hal::kMinRestLength_m;
  double max_rest_length_m = hal::kMaxRestLength_m;
  // 3 N·m motor on a 1 cm spool (paper Table I): above this tension a motor cannot shorten its
  // cable any further, it can still pay cable out. The winch's stall point too.
  double stall_tension_N = 300.0;
  // Winch only. Reeling-in speed at zero tension; the curve falls linearly to 0 at
  // stall_tension_N. speed_mps·speed_scale still caps the speed (the drive's own limit).
  // The paper gives 0.2-0.3 m/s for the motors; the middle is taken.
  double no_load_speed_mps = 0.25;
  // Winch only. Above this tension the gearbox slips and the cable pays out at the curve's slope,
  // no_load_speed_mps·(T − holding)/stall_tension_N, whatever the command. Equal to the stall
  // tension by default: a back-drivable gear train holds exactly what the motor can pull.
  double holding_tension_N = 300.0;
  // Winch only. First-order lag of the spool speed behind the drive's demand; 0 = none.
  double lag_time_constant_s = 0.0;
};

struct ContactConfig {
  double friction = 1.0;     // endcap–ground Coulomb coefficient (NTRT)
  double restitution = 0.0;  // rubber endcaps on soil: no bounce
  // Rods collide with each other, capsule against capsule, with the friction and restitution
  // above. Off only to compare with the old model, in which rods passed through each other.
  bool rod_rod = true;
  // Mean normal force over a control period above which an endcap reports contact. A resting
  // endcap carries about a third of the 177 N weight (≈ 59 N); 5 N rejects grazing contacts.
  double sensor_threshold_N = 5.0;
  // Only contacts on an endcap's sphere (within one rod radius of the node, plus 1 mm) load its
  // sensor, as on the real robot; a touch on the rod's shaft is not seen. Off: the near half of
  // the rod counts. Measured: it changes nothing today (14 closed-loop runs, flat and hills,
  // identical to the bit, state accuracy 1.0 either way): a capsule meets a plane only on its end
  // spheres, and the hills' shaft contact points carried no load. On, so that it stays honest
  // when a model change makes shaft contacts bear weight.
  bool endcap_sphere_only = true;
  // Sensor imperfections, on by default; seeded, per reading (one control period).
  // Gaussian noise on the mean force: 1 N is 2 % of what a resting endcap carries (~59 N), the
  // single-part force repeatability (1σ) of a force-sensing resistor (Interlink FSR 400 Series
  // Data Sheet: ±2 % single part, ±6 % part to part). Against the 5 N threshold it makes a false
  // contact on an unloaded endcap a 4σ event.
  double force_noise_N = 1.0;
  // No datasheet gives these; assumed, and the sensitivity table shows what they cost. A bit
  // inverted between the sensor and its frame (chatter, EMI) in 1 of 1,000 readings, and a read
  // that does not answer in its period (ADC/I2C timeout) in 1 of 1,000.
  double noise_flip_probability = 0.001;
  double dropout_probability = 0.001;
  // Age of a reading when it is reported, a whole number of control periods (at most
  // kMaxSensorLatencyPeriods): one period, a sample averaged over a period and sent the next.
  // The sensor's own response (FSR rise time < 3 µs) is negligible.
  double latency_s = 0.01;
};

inline constexpr int kMaxSensorLatencyPeriods = 32;

// The virtual IMU at each rod's centre (sim_hal/sensing/virtual_imu.hpp). Defaults from the Bosch
// BMI088 data sheet (BST-BMI088-DS001, section 1 "Specification", typical values), a 6-axis part
// built for robots and drones; 1 g = 9.80665 m/s².
struct ImuConfig {
  // Samples per second, both sensors; the part offers 12.5-1600 Hz (accel) and 100-2000 Hz
  // (gyro); 200 Hz is offered by both and is twice the control rate. Samples are taken at
  // physics steps, so it must divide the physics rate.
  double output_rate_hz = 200.0;
  // White noise: accelerometer 160 µg/√Hz, gyro 0.014 °/s/√Hz (typical). A sample at rate f
  // carries density·sqrt(f) (1σ): white noise of that density seen through samples 1/f apart,
  // the discrete form IMU simulators and calibration tools (Kalibr) use.
  double accel_noise_density_mps2_per_sqrt_hz = 1.569e-3;
  double rate_noise_density_radps_per_sqrt_hz = 2.443e-4;
  // Turn-on bias, drawn per axis and IMU from the seed (1σ): zero-g offset ±20 mg, zero-rate
  // offset ±1 °/s (typical). A board would calibrate them at rest; the simulator does not.
  double accel_bias_mps2 = 0.196;
  double rate_bias_radps = 0.01745;
  // Bias drift, a random walk (1σ after one second). The data sheet gives the gyro's bias
  // stability, 2 °/h (Allan minimum), and no accelerometer figure: taken as that drift reached in
  // 100 s for the gyro, 9.7e-6 rad/s / √100 s; for the accelerometer assumed 0.1 mg/√s.
  double accel_bias_walk_mps2_per_sqrt_s = 9.8e-4;
  double rate_bias_walk_radps_per_sqrt_s = 9.7e-7;
  // Full scale: the power-on ranges, ±6 g (ACC_RANGE reset value) and ±2000 °/s (GYRO_RANGE
  // reset value); a reading beyond them clamps.
  double accel_range_mps2 = 58.84;
  double rate_range_radps = 34.91;
};

enum class TerrainKind : std::uint8_t { kFlat, kIncline, kHills };

struct HillsConfig {
  std::uint64_t seed = 1;       // the terrain's own seed, independent of the run seed
  double max_grade = 0.33;      // steepest slope of the surface (paper: hills up to 33 %)
  double feature_size_m = 4.0;  // largest hill radius; radii are drawn in [0.5, 1]·feature
  double extent_m = 100.0;      // side of the square hill field centred on the origin
  // Heightfield sample spacing. Numerical: at 0.5 m the smallest hill (radius 2 m) still has 8
  // samples across, and a rod touches ~4x fewer triangles than at 0.25 m (hills cost ~21 vs
  // ~53 µs per step).
  double grid_m = 0.5;
};

struct TerrainConfig {
  TerrainKind kind = TerrainKind::kFlat;
  double grade = 0.2;                // incline: rise over run (0.2 = 20 %, paper §VI)
  double incline_direction_rad = 0;  // incline: azimuth of the uphill direction, from +x
  HillsConfig hills;                 // hills: beyond the field the ground is flat at height 0
};

struct ImpulseFault {
  double time_s = 0.0;
  std::array<double, 3> impulse_Ns{0.0, 0.0, 0.0};  // on the whole robot, equal per unit mass
};

struct CableFault {
  int cable = 0;
  double time_s = 0.0;
};

struct FaultConfig {
  std::vector<ImpulseFault> impulses;
  std::vector<CableFault> stuck_motors;   // rest length frozen from time_s on; commands ignored
  std::vector<CableFault> broken_cables;  // no force from time_s on
};

struct StartConfig {
  int face_down = 0;            // firmware/topology face index, 0..19
  double yaw_rad = 0.0;         // about the vertical, after turning the face down
  double drop_height_m = 0.05;  // lowest endcap above the terrain at release
  double x_m = 0.0;             // horizontal position of the centre at release
  double y_m = 0.0;
};

// Model errors that `superball train --randomise` draws once per episode, from the episode's seed,
// so that a pool learns to roll across them: uniform in each [min, max]. The rows of the
// sensitivity table (docs/RESULTS.md). The simulator itself never reads these.
struct RandomiseConfig {
  std::array<double, 2> damping_Ns_per_m{67.0,
                                         200.0};  // critical (rod.endcap_mass_share 0) .. NTRT
  std::array<double, 2> stiffness_N_per_m{500.0, 3000.0};  // paper Table I passive .. §VI
  std::array<double, 2> endcap_mass_share{0.0, 0.5};
  std::array<double, 2> friction{0.6, 1.0};
  // Multiplies the contact's force noise, flip and dropout rates (probabilities stay at most 1;
  // latency stays).
  std::array<double, 2> sensor_noise_scale{0.0, 2.0};
  double winch_probability = 0.5;  // the episode's motor is the winch curve, else the ideal one
};

struct SimConfig {
  RodConfig rod;
  CableConfig cable;
  MotorConfig motor;
  ContactConfig contact;
  ImuConfig imu;
  TerrainConfig terrain;
  FaultConfig faults;
  StartConfig start;
  RandomiseConfig randomise;
  double control_rate_hz = 100.0;  // paper Table I; contacts are sampled at this rate
  double physics_dt_s = 0.001;     // fixed step; must divide the control period
  double gravity_mps2 = 9.81;
  // Sequential-impulse iterations per step. Bullet's default; numerical, not physical, but it
  // changes the trajectory, so it is configured with the rest.
  int solver_iterations = 10;

  // Derived quantities: the one place they are computed.
  double nominal_cable_length_m() const;  // L·sqrt(3/8)
  double initial_rest_length_m() const;   // nominal length − pretension/stiffness
  int physics_steps_per_control_period() const;
  int physics_steps_per_imu_sample() const;
  double total_mass_kg() const;
  // Critical damping of one cable between two rod ends (see CableConfig::damping_Ns_per_m).
  double critical_cable_damping_Ns_per_m() const;
  int sensor_latency_periods() const;
};

// Throws ConfigError naming the first invalid key.
void validate(const SimConfig& config);

// JSON text <-> config. Missing keys keep their defaults; unknown keys and bad values throw
// ConfigError naming the key. The result is validated.
SimConfig parse_sim_config(std::string_view json_text);
SimConfig load_sim_config(const std::string& path);
std::string to_json_text(const SimConfig& config);
void save_sim_config(const SimConfig& config, const std::string& path);

// Applies one CLI override "dotted.key=value" (e.g. "motor.speed_mps=0.3",
// "terrain.kind=hills", "faults.impulses=[{\"time_s\":5,\"impulse_Ns\":[30,0,0]}]"). The value is
// read as JSON when it parses as JSON, otherwise as a string. Throws ConfigError naming the key;
// on error the config is unchanged.
void apply_override(SimConfig& config, std::string_view assignment);

std::string_view terrain_kind_name(TerrainKind kind);
std::string_view motor_model_name(MotorModel model);

}  // namespace sb::sim
