#pragma once
// What one training episode randomises, so that a pool learns to generalise over it: the start
// face and yaw, the goal direction, and optionally a broken cable and the hill field. An episode
// is fully described by (EpisodeConfig, EpisodeSpec); the spec is drawn from one episode seed.
#include <cstdint>
#include <vector>

#include "sim_hal/config/sim_config.hpp"
#include "sim_hal/lockstep/run_figures.hpp"

namespace sb::train {

struct EpisodeConfig {
  sim::SimConfig sim;        // terrain kind, motor speed, ... (start and faults are overwritten)
  double duration_s = 60.0;  // paper §V: 60 s episodes
  double settle_s = sim::kStartSettle_s;  // before the clock starts, as the lockstep runner does
  double goal_distance_m = 100.0;         // far enough that no 60 s episode reaches it
  bool broken_muscle_random = false;
  // Scale a flop team's forward progress by the share of the episode its cables spent within the
  // motors' stall tension, so pools that roll by straining the cables lose to ones that do not.
  bool penalise_over_stall = false;
  // Scale it by stop_penalty_bound_s / the longest stop when that stop is longer
  // (stop_penalised_m). A bound below the 5 s a stop is a failure at acts on the episodes that
  // come close to one, which are many more than those that fail.
  bool penalise_stops = false;
  double stop_penalty_bound_s = sim::kLongestAllowedStop_s;
  // Scale it by the square of the share of the episode every board named a face
  // (unknown_penalised_m).
  bool penalise_unknown = false;
  // HIL's timing in the lockstep runner (sim::apply_jitter): board phases and late frames, so a
  // pool is not tuned to a perfectly lockstep bus.
  bool jitter = false;
  // Draw the model errors of sim.randomise once per episode (train --randomise). Validation
  // episodes keep the nominal model, so their figures compare with an unrandomised run's.
  bool randomise = false;
};

// One episode's draw from sim::RandomiseConfig.
struct ModelDraw {
  double damping_Ns_per_m = 0.0;
  double stiffness_N_per_m = 0.0;
  double endcap_mass_share = 0.0;
  double friction = 0.0;
  double sensor_noise_scale = 1.0;
  bool winch = false;
};

struct EpisodeSpec {
  std::uint64_t seed = 1;  // the simulation's own seed (contact noise, ...)
  int start_face = 0;
  double yaw_rad = 0.0;
  double goal_angle_rad = 0.0;  // azimuth of the goal seen from the start, from +x
  int broken_cable = -1;        // -1: none
  std::uint64_t hills_seed = 1;
  bool randomised = false;  // model holds this episode's draw
  ModelDraw model{};
};

// Uniform start face (0-19), yaw and goal direction in [0, 2 pi), a uniform broken cable when
// config.broken_muscle_random, a fresh hill field when the terrain is hills, the model errors
// when config.randomise.
EpisodeSpec draw_episode(const EpisodeConfig& config, std::uint64_t episode_seed);

// The fixed validation set: `count` episodes cycling closed and open start faces, spreading
// goal directions evenly round the circle and yaws by the golden angle (independent of the run
// seed, so validation figures of different runs compare).
std::vector<EpisodeSpec> validation_episodes(const EpisodeConfig& config, int count);

// The simulator config of one episode: config.sim with the spec's start, fault, hill seed and,
// when randomised, its model draw.
sim::SimConfig episode_sim_config(const EpisodeConfig& config, const EpisodeSpec& spec);

}  // namespace sb::train
