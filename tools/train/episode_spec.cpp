#include "tools/train/episode_spec.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "firmware/topology/faces.hpp"
#include "tools/train/rng.hpp"

namespace sb::train {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;
constexpr double kGoldenAngle_rad = std::numbers::pi * (3.0 - 2.2360679774997896964);

// Faces 0..19 by kind, so the validation set can alternate them.
std::vector<int> faces_of(topo::FaceKind kind) {
  std::vector<int> out;
  for (int f = 0; f < topo::kFaces; ++f) {
    if (topo::kFaceList[static_cast<std::size_t>(f)].kind == kind) out.push_back(f);
  }
  return out;
}

}  // namespace

EpisodeSpec draw_episode(const EpisodeConfig& config, std::uint64_t episode_seed) {
  TrainRng rng(episode_seed);
  EpisodeSpec s;
  s.seed = rng.next_u64();
  s.start_face = static_cast<int>(rng.below(topo::kFaces));
  s.yaw_rad = rng.uniform(0.0, kTwoPi);
  s.goal_angle_rad = rng.uniform(0.0, kTwoPi);
  // Drawn whether used or not, so that switching an option does not reshuffle the others.
  const int cable = static_cast<int>(rng.below(topo::kCables));
  const std::uint64_t hills = rng.next_u64();
  const sim::RandomiseConfig& r = config.sim.randomise;
  const auto in = [&rng](const std::array<double, 2>& range) {
    return rng.uniform(range[0], range[1]);
  };
  ModelDraw m;
  m.damping_Ns_per_m = in(r.damping_Ns_per_m);
  m.stiffness_N_per_m = in(r.stiffness_N_per_m);
  m.endcap_mass_share = in(r.endcap_mass_share);
  m.friction = in(r.friction);
  m.sensor_noise_scale = in(r.sensor_noise_scale);
  m.winch = rng.uniform(0.0, 1.0) < r.winch_probability;
  s.randomised = config.randomise;
  if (s.randomised) s.model = m;
  s.broken_cable = config.broken_muscle_random ? cable : -1;
  s.hills_seed =
      config.sim.terrain.kind == sim::TerrainKind::kHills ? hills : config.sim.terrain.hills.seed;
  return s;
}

std::vector<EpisodeSpec> validation_episodes(const EpisodeConfig& config, int count) {
  const std::vector<int> closed = faces_of(topo::FaceKind::kClosed);
  const std::vector<int> open = faces_of(topo::FaceKind::kOpen);
  std::vector<EpisodeSpec> out;
  for (int k = 0; k < count; ++k) {
    EpisodeSpec s;
    s.seed = 1000 + static_cast<std::uint64_t>(k);
    const std::vector<int>& faces = k % 2 == 0 ? closed : open;
    // Stride 3 through each list: spread over the faces, not neighbours.
    s.start_face = faces[static_cast<std::size_t>((3 * (k / 2)) % static_cast<int>(faces.size()))];
    // The golden angle: with yaw 0 some (face, goal) pairs are exact mirror images of others
    // and score identically, wasting validation episodes.
    s.yaw_rad = std::fmod(kGoldenAngle_rad * static_cast<double>(k), kTwoPi);
    s.goal_angle_rad = kTwoPi * static_cast<double>(k) / static_cast<double>(count);
    // Cables spread over the 24 with a stride coprime to 24.
    s.broken_cable = config.broken_muscle_random ? (7 * k + 3) % topo::kCables : -1;
    s.hills_seed = config.sim.terrain.kind == sim::TerrainKind::kHills
                       ? 5000 + static_cast<std::uint64_t>(k)
                       : config.sim.terrain.hills.seed;
    out.push_back(s);
  }
  return out;
}

sim::SimConfig episode_sim_config(const EpisodeConfig& config, const EpisodeSpec& spec) {
  sim::SimConfig c = config.sim;
  c.start.face_down = spec.start_face;
  c.start.yaw_rad = spec.yaw_rad;
  c.start.x_m = 0.0;
  c.start.y_m = 0.0;
  c.terrain.hills.seed = spec.hills_seed;
  if (spec.randomised) {
    const ModelDraw& m = spec.model;
    c.cable.damping_Ns_per_m = m.damping_Ns_per_m;
    c.cable.stiffness_N_per_m = m.stiffness_N_per_m;
    c.rod.endcap_mass_share = m.endcap_mass_share;
    c.contact.friction = m.friction;
    c.contact.force_noise_N *= m.sensor_noise_scale;
    c.contact.noise_flip_probability =
        std::min(1.0, c.contact.noise_flip_probability * m.sensor_noise_scale);
    c.contact.dropout_probability =
        std::min(1.0, c.contact.dropout_probability * m.sensor_noise_scale);
    c.motor.model = m.winch ? sim::MotorModel::kWinch : sim::MotorModel::kIdeal;
  }
  if (spec.broken_cable >= 0) {
    c.faults.broken_cables.push_back({.cable = spec.broken_cable, .time_s = 0.0});
  }
  return c;
}

}  // namespace sb::train
