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

namespace sb::sim {

// Thrown for any invalid configuration; what() starts with the offending key, e.g.
// "motor.speed_mps: must be > 0 (got -1)".
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct RodConfig {
  double length_m = 1.5;    // paper §VI
  double mass_kg = 3.0;     // paper §VI; modelled as a uniform solid cylinder
  double radius_m = 0.031;  // NTRT SuperBallModel; also the endcap radius (capsule ends)
};

struct CableConfig {
  double stiffness_N_per_m = 3000.0;  // paper §VI
  // NTRT used 200 N·s/m, which makes a single cable ~3x overdamped on these rods. The default is
  // critical damping of the stiffest single-cable mode: a cable between two rod ends, each moving
  // across its rod with effective mass m/4 (uniform rod), reduced mass m/8 = 0.375 kg:
  // c = 2·sqrt(k·m/8) = 2·sqrt(3000·0.375) ≈ 67 N·s/m. Set 200 to reproduce NTRT.
  double damping_Ns_per_m = 67.0;
  // Tension of every cable in the nominal (unloaded) icosahedron. The initial rest length is
  // derived from it, not configured: L0 = L·sqrt(3/8) − pretension/stiffness (≈ 0.902 m).
  double pretension_N = 50.0;
};

struct MotorConfig {
  double speed_mps = 0.2;  // rest-length rate limit; paper §VI trains at 0.2, also runs 0.3, 0.02
  double speed_scale = 1.0;        // global fault knob: every motor runs at speed_mps·speed_scale
  double min_rest_length_m = 0.6;  // NTRT Iscen controller
  double max_rest_length_m = 1.1;
  // 3 N·m motor on a 1 cm spool (paper Table I): above this tension a motor cannot shorten its
  // cable any further, it can still pay cable out.
  double stall_tension_N = 300.0;
};

struct ContactConfig {
  double friction = 1.0;     // endcap–ground Coulomb coefficient (NTRT)
  double restitution = 0.0;  // rubber endcaps on soil: no bounce
  // Mean normal force over a control period above which an endcap reports contact. A resting
  // endcap carries about a third of the 177 N weight (≈ 59 N); 5 N rejects grazing contacts.
  double sensor_threshold_N = 5.0;
  double noise_flip_probability = 0.0;  // per reading: the contact bit is inverted
  double dropout_probability = 0.0;     // per reading: the sensor does not answer (valid = false)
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

struct SimConfig {
  RodConfig rod;
  CableConfig cable;
  MotorConfig motor;
  ContactConfig contact;
  TerrainConfig terrain;
  FaultConfig faults;
  StartConfig start;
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
  double total_mass_kg() const;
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

}  // namespace sb::sim
