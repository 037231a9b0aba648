// Training with the physics in the loop, on ctest-sized runs: fitness improves, the result does
// not depend on the thread count, a resumed run equals an uninterrupted one, an episode is a pure
// function of (pool, config, seed), and the output directory holds what it promises.
#include <gtest/gtest.h>

#include <array>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "policies/pool_file.hpp"
#include "tools/train/checkpoint.hpp"
#include "tools/train/flop_team.hpp"
#include "tools/train/train_options.hpp"
#include "tools/train/train_run.hpp"
#include "tools/train/trainer.hpp"

namespace sb::train {
namespace {

TrainOptions tiny(ControllerKind kind, int generations, int teams, int population,
                  double episode_s) {
  TrainOptions o;
  o.controller = kind;
  o.generations = generations;
  o.teams = teams;
  o.population = population;
  o.episode.duration_s = episode_s;
  o.episode.settle_s = 1.0;
  o.validation_episodes = 2;
  o.seed = 3;
  return o;
}

std::array<std::uint8_t, fw::kPoolRecordBytes> pool_bytes(const fw::Pool& pool) {
  std::array<std::uint8_t, fw::kPoolRecordBytes> out{};
  EXPECT_EQ(fw::serialize_pool(pool, out), out.size());
  return out;
}

std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::filesystem::path scratch(const std::string& name) {
  std::filesystem::path dir = std::filesystem::path(testing::TempDir()) / ("sb_train_" + name);
  std::filesystem::remove_all(dir);
  return dir;
}

// A real check: the population as a whole must get better, not only its luckiest team. With this
// seed (ci build, the default sensor noise) generation 0's mean is 0.05 m and the last two
// generations average 0.86 m; the best team goes from 1.9 m to 2.3 m (10 s episodes). Five
// generations were enough before the sensors had noise.
TEST(Training, FitnessImprovesOverAFewGenerations) {
  constexpr int kGenerations = 7;
  Trainer trainer(tiny(ControllerKind::kFlop, kGenerations, 12, 6, 10.0));
  std::vector<GenerationStats> curve;
  while (!trainer.finished()) curve.push_back(trainer.run_generation(2));
  ASSERT_EQ(curve.size(), static_cast<std::size_t>(kGenerations));
  double best_later = -1e9;
  for (std::size_t g = 1; g < curve.size(); ++g) {
    best_later = std::max(best_later, curve[g].best_fitness_m);
  }
  EXPECT_GT(best_later, curve[0].mean_fitness_m);
  EXPECT_GT(best_later, curve[0].best_fitness_m) << "a later generation must beat generation 0";
  const double late_mean_m =
      0.5 * (curve[kGenerations - 2].mean_fitness_m + curve[kGenerations - 1].mean_fitness_m);
  EXPECT_GT(late_mean_m, curve[0].mean_fitness_m + 0.4)
      << "generation 0 mean " << curve[0].mean_fitness_m << ", last two " << late_mean_m;
  const Validation v = trainer.validate(2);
  EXPECT_GT(v.chosen.fitness_m, curve[0].mean_fitness_m);
  EXPECT_GE(v.chosen.fitness_m, v.other.fitness_m);
}

TEST(Training, OneOrTwoThreadsGiveTheBitIdenticalPool) {
  auto run = [](int threads) {
    Trainer t(tiny(ControllerKind::kFlop, 2, 6, 4, 3.0));
    while (!t.finished()) t.run_generation(threads);
    const Validation v = t.validate(threads);
    return std::make_pair(checkpoint_json(t.options(), t.state()),
                          pool_bytes(pool_from_team(v.chosen.genes)));
  };
  const auto one = run(1);
  const auto two = run(2);
  EXPECT_EQ(one.second, two.second);
  EXPECT_EQ(one.first, two.first) << "populations, histories and RNG state must match too";
}

TEST(Training, ResumeContinuesBitIdentically) {
  const TrainOptions o = tiny(ControllerKind::kFlop, 3, 6, 4, 3.0);
  const std::filesystem::path straight_dir = scratch("straight");
  const std::filesystem::path split_dir = scratch("split");

  Trainer straight(o);
  const RunReport a = train_into(straight, straight_dir, 2);

  TrainOptions first = o;
  first.generations = 1;
  Trainer part(first);
  train_into(part, split_dir, 2);
  Checkpoint c = load_checkpoint(split_dir / "checkpoint.json");
  EXPECT_EQ(c.state.generations_done, 1);
  c.options.generations = 3;
  Trainer resumed(c.options, c.state);
  const RunReport b = train_into(resumed, split_dir, 2);

  EXPECT_EQ(read_text(straight_dir / "checkpoint.json"), read_text(split_dir / "checkpoint.json"));
  EXPECT_EQ(read_text(straight_dir / "curve.csv"), read_text(split_dir / "curve.csv"));
  const policies::PoolFile pa = policies::read_pool_file(straight_dir / "pool.json");
  const policies::PoolFile pb = policies::read_pool_file(split_dir / "pool.json");
  EXPECT_EQ(pool_bytes(pa.pool), pool_bytes(pb.pool));
  EXPECT_EQ(a.validation.chosen.fitness_m, b.validation.chosen.fitness_m);
}

TEST(Training, CheckpointTextRoundTrips) {
  Trainer t(tiny(ControllerKind::kSine, 1, 4, 3, 2.0));
  t.run_generation(2);
  const std::string text = checkpoint_json(t.options(), t.state());
  const Checkpoint c = parse_checkpoint(text, "memory");
  EXPECT_EQ(checkpoint_json(c.options, c.state), text);
  EXPECT_THROW(parse_checkpoint("{\"format\": 1}", "memory"), std::runtime_error);
}

TEST(Training, AFromPoolRunStartsEveryPopulationAroundThePoolAndRecordsIt) {
  const fw::Pool pool = policies::load_pool_file(SB_STRAINING_POOL_FILE);
  TrainOptions o = tiny(ControllerKind::kFlop, 1, 4, 3, 2.0);
  o.initial_team = team_from_pool(pool);
  o.initial_pool = SB_STRAINING_POOL_FILE;
  const Trainer t(o);
  const std::vector<Population>& pops = t.coevolution().populations();
  ASSERT_EQ(pops.size(), o.initial_team.size());
  int moved = 0;
  for (std::size_t role = 0; role < pops.size(); ++role) {
    EXPECT_EQ(pops[role][0].genes, o.initial_team[role]) << "member 0 is the pool's, role " << role;
    for (std::size_t i = 1; i < pops[role].size(); ++i) {
      for (std::size_t g = 0; g < pops[role][i].genes.size(); ++g) {
        // Mutated by sigma (5 cm) around the pool's target, not drawn over the whole range.
        EXPECT_NEAR(pops[role][i].genes[g], o.initial_team[role][g], 0.3);
        moved += pops[role][i].genes[g] != o.initial_team[role][g] ? 1 : 0;
      }
    }
  }
  EXPECT_GT(moved, 0) << "the other members are mutated";
  EXPECT_EQ(pool_bytes(pool_from_team(o.initial_team)), pool_bytes(pool));
  const std::string text = checkpoint_json(t.options(), t.state());
  const Checkpoint c = parse_checkpoint(text, "memory");
  EXPECT_EQ(c.options.initial_team, o.initial_team);
  EXPECT_EQ(c.options.initial_pool, o.initial_pool);
  EXPECT_EQ(checkpoint_json(c.options, c.state), text);
  TrainOptions sine = tiny(ControllerKind::kSine, 1, 4, 3, 2.0);
  sine.initial_team = o.initial_team;
  EXPECT_THROW(sine.validate(), std::invalid_argument);
}

TEST(Training, AnEpisodeIsAPureFunctionOfPoolConfigAndSeed) {
  EpisodeConfig config;
  config.duration_s = 3.0;
  config.settle_s = 1.0;
  std::vector<std::vector<double>> genes(24, {0.85, 0.95});
  genes[3] = {0.7, 1.05};
  const fw::Pool pool = pool_from_team(genes);
  const TeamResult a = evaluate_flop_team(pool, config, 99);
  const TeamResult b = evaluate_flop_team(pool, config, 99);
  EXPECT_EQ(a.fitness_m, b.fitness_m);
  EXPECT_EQ(a.displacement_m, b.displacement_m);
  EXPECT_EQ(a.max_tension_N, b.max_tension_N);
  const EpisodeSpec s1 = draw_episode(config, 99);
  const EpisodeSpec s2 = draw_episode(config, 100);
  EXPECT_TRUE(s1.start_face != s2.start_face || s1.goal_angle_rad != s2.goal_angle_rad);
}

TEST(Training, JitterIsPartOfTheEpisodeItsCheckpointAndItsFigures) {
  TrainOptions o = tiny(ControllerKind::kFlop, 1, 2, 2, 3.0);
  o.episode.jitter = true;
  EXPECT_TRUE(parse_train_options(to_json_text(o)).episode.jitter);
  o.episode.jitter = false;
  EXPECT_FALSE(parse_train_options(to_json_text(o)).episode.jitter);

  EpisodeConfig config;
  config.duration_s = 3.0;
  config.settle_s = 1.0;
  config.jitter = true;
  const fw::Pool pool = pool_from_team(std::vector<std::vector<double>>(24, {0.85, 0.95}));
  const TeamResult a = evaluate_flop_team(pool, config, 42);
  const TeamResult b = evaluate_flop_team(pool, config, 42);
  EXPECT_EQ(a.displacement_m, b.displacement_m) << "jitter is seeded";
  ASSERT_TRUE(a.has_figures);
  EXPECT_EQ(a.figures.targets_total, 1);
  EXPECT_EQ(a.figures.stops.unknown_state_s, b.figures.stops.unknown_state_s);
  EXPECT_FALSE(a.figures.outcome_detail.empty());
}

// One 10 s episode of the straining pool run twice: as it is, and with one fitness option of
// EpisodeConfig switched on. The run is the same; only the fitness may differ.
struct PlainAndPenalised {
  TeamResult plain;
  TeamResult penalised;
};

PlainAndPenalised with_and_without(bool EpisodeConfig::*option,
                                   double stop_penalty_bound_s = sim::kLongestAllowedStop_s) {
  EpisodeConfig config;
  config.duration_s = 10.0;
  config.settle_s = 1.0;
  config.stop_penalty_bound_s = stop_penalty_bound_s;
  const fw::Pool pool = policies::load_pool_file(SB_STRAINING_POOL_FILE);
  // An episode in which the pool strains its cables (5 % of the time over the stall; seed 5 did
  // until the recoveries' unknown bound went to 0.5 s, then not at all in its 10 s).
  constexpr std::uint64_t kSeed = 2;
  PlainAndPenalised out;
  out.plain = evaluate_flop_team(pool, config, kSeed);
  config.*option = true;
  out.penalised = evaluate_flop_team(pool, config, kSeed);
  return out;
}

TEST(Training, OverStallPenaltyScalesOnlyForwardProgress) {
  static_assert(flop_fitness_m(10.0, 0.25, false) == 10.0);
  static_assert(flop_fitness_m(10.0, 0.25, true) == 7.5);
  static_assert(flop_fitness_m(-2.0, 0.5, true) == -2.0, "straining never helps going backwards");
  static_assert(flop_fitness_m(4.0, 0.0, true) == 4.0);

  // The same episode with and without it: the same run, the fitness scaled by the measured share.
  const auto [plain, penalised] = with_and_without(&EpisodeConfig::penalise_over_stall);
  ASSERT_GT(plain.progress_toward_goal_m, 1.0) << "the pool must roll";
  EXPECT_EQ(penalised.progress_toward_goal_m, plain.progress_toward_goal_m);
  EXPECT_GT(plain.share_over_stall_tension, 0.0)
      << "the pool evolved without the penalty strains its cables";
  EXPECT_LT(plain.share_over_stall_tension, 1.0);
  EXPECT_DOUBLE_EQ(penalised.fitness_m,
                   plain.progress_toward_goal_m * (1.0 - plain.share_over_stall_tension));
}

TEST(Training, StopPenaltyScalesForwardProgressByTheBoundOverTheLongestStop) {
  static_assert(stop_penalised_m(10.0, 4.9, 5.0) == 10.0, "no stop over the bound: unchanged");
  static_assert(stop_penalised_m(10.0, 5.0, 5.0) == 10.0);
  static_assert(stop_penalised_m(10.0, 10.0, 5.0) == 5.0, "a stop twice the bound halves it");
  static_assert(stop_penalised_m(-2.0, 30.0, 5.0) == -2.0, "going the wrong way is not rescaled");
  const auto [plain, penalised] = with_and_without(&EpisodeConfig::penalise_stops);
  ASSERT_TRUE(plain.has_figures);
  EXPECT_DOUBLE_EQ(
      penalised.fitness_m,
      stop_penalised_m(plain.fitness_m, plain.figures.stops.longest_without_state_change_s,
                       sim::kLongestAllowedStop_s));
  // A lower bound (--stop-penalty-bound) reaches a stop the 5 s one lets pass.
  const double longest_s = plain.figures.stops.longest_without_state_change_s;
  ASSERT_GT(longest_s, 1.0) << "the episode must have a stop to count from";
  const auto [plain_again, lower] = with_and_without(&EpisodeConfig::penalise_stops, 1.0);
  EXPECT_EQ(plain_again.fitness_m, plain.fitness_m);
  EXPECT_DOUBLE_EQ(lower.fitness_m, stop_penalised_m(plain.fitness_m, longest_s, 1.0));
  EXPECT_LT(lower.fitness_m, plain.fitness_m);
}

TEST(Training, UnknownPenaltyScalesForwardProgressByTheKnownShareSquared) {
  static_assert(unknown_penalised_m(10.0, 0.0, 60.0) == 10.0, "always on a face: unchanged");
  static_assert(unknown_penalised_m(10.0, 30.0, 60.0) == 2.5, "half the time unknown: a quarter");
  static_assert(unknown_penalised_m(10.0, 90.0, 60.0) == 0.0, "never below nothing");
  static_assert(unknown_penalised_m(-2.0, 30.0, 60.0) == -2.0, "going the wrong way is kept");
  static_assert(unknown_penalised_m(10.0, 30.0, 0.0) == 10.0, "no episode, no share");
  const auto [plain, penalised] = with_and_without(&EpisodeConfig::penalise_unknown);
  ASSERT_TRUE(plain.has_figures);
  ASSERT_GT(plain.figures.stops.unknown_state_s, 0.0) << "the episode must lose its face at times";
  EXPECT_EQ(penalised.progress_toward_goal_m, plain.progress_toward_goal_m);
  EXPECT_LT(penalised.fitness_m, plain.fitness_m);
  EXPECT_DOUBLE_EQ(penalised.fitness_m,
                   unknown_penalised_m(plain.fitness_m, plain.figures.stops.unknown_state_s, 10.0));
}

TEST(Training, EpisodesRandomiseStartGoalAndOptionalFaults) {
  EpisodeConfig config;
  std::vector<int> faces(20, 0);
  for (std::uint64_t s = 0; s < 400; ++s) {
    const EpisodeSpec e = draw_episode(config, s);
    ASSERT_GE(e.start_face, 0);
    ASSERT_LT(e.start_face, 20);
    ++faces[static_cast<std::size_t>(e.start_face)];
    EXPECT_EQ(e.broken_cable, -1);
  }
  for (int n : faces) EXPECT_GT(n, 5) << "every start face is drawn";
  config.broken_muscle_random = true;
  config.sim.terrain.kind = sim::TerrainKind::kHills;
  const EpisodeSpec e = draw_episode(config, 7);
  EXPECT_GE(e.broken_cable, 0);
  EXPECT_LT(e.broken_cable, 24);
  const sim::SimConfig sc = episode_sim_config(config, e);
  ASSERT_EQ(sc.faults.broken_cables.size(), 1u);
  EXPECT_EQ(sc.faults.broken_cables[0].time_s, 0.0);
  EXPECT_NE(sc.terrain.hills.seed, draw_episode(config, 8).hills_seed) << "a new hill field";
  EXPECT_EQ(draw_episode(config, 7).start_face, e.start_face)
      << "options do not reshuffle the rest of the spec";

  const std::vector<EpisodeSpec> v = validation_episodes(config, 8);
  ASSERT_EQ(v.size(), 8u);
  EXPECT_NE(v[0].start_face, v[1].start_face);
}

TEST(Training, RandomiseDrawsEachModelErrorInItsRangeFromTheEpisodeSeed) {
  EpisodeConfig config;
  const sim::SimConfig nominal = episode_sim_config(config, draw_episode(config, 5));
  EXPECT_FALSE(draw_episode(config, 5).randomised) << "without --randomise, the nominal model";
  EXPECT_EQ(nominal.cable.damping_Ns_per_m, config.sim.cable.damping_Ns_per_m);
  EXPECT_EQ(nominal.cable.stiffness_N_per_m, config.sim.cable.stiffness_N_per_m);
  EXPECT_EQ(nominal.contact.force_noise_N, config.sim.contact.force_noise_N);
  EXPECT_EQ(nominal.motor.model, config.sim.motor.model);

  config.randomise = true;
  const sim::RandomiseConfig& r = config.sim.randomise;
  const auto inside = [](double v, const std::array<double, 2>& range) {
    return v >= range[0] && v <= range[1];
  };
  int winch = 0;
  double min_damping = 1e9;
  double max_damping = 0;
  constexpr int kEpisodes = 400;
  for (std::uint64_t seed = 0; seed < kEpisodes; ++seed) {
    const EpisodeSpec e = draw_episode(config, seed);
    ASSERT_TRUE(e.randomised);
    const sim::SimConfig c = episode_sim_config(config, e);
    EXPECT_TRUE(inside(c.cable.damping_Ns_per_m, r.damping_Ns_per_m));
    EXPECT_TRUE(inside(c.cable.stiffness_N_per_m, r.stiffness_N_per_m));
    EXPECT_TRUE(inside(c.rod.endcap_mass_share, r.endcap_mass_share));
    EXPECT_TRUE(inside(c.contact.friction, r.friction));
    EXPECT_TRUE(inside(e.model.sensor_noise_scale, r.sensor_noise_scale));
    EXPECT_DOUBLE_EQ(c.contact.force_noise_N,
                     config.sim.contact.force_noise_N * e.model.sensor_noise_scale);
    EXPECT_DOUBLE_EQ(c.contact.dropout_probability,
                     config.sim.contact.dropout_probability * e.model.sensor_noise_scale);
    EXPECT_NO_THROW(sim::validate(c));
    winch += c.motor.model == sim::MotorModel::kWinch ? 1 : 0;
    min_damping = std::min(min_damping, c.cable.damping_Ns_per_m);
    max_damping = std::max(max_damping, c.cable.damping_Ns_per_m);
    // The model draw comes after the old draws: randomising reshuffles nothing else.
    EpisodeConfig plain = config;
    plain.randomise = false;
    EXPECT_EQ(draw_episode(plain, seed).start_face, e.start_face);
    EXPECT_EQ(draw_episode(plain, seed).goal_angle_rad, e.goal_angle_rad);
  }
  EXPECT_NEAR(winch, kEpisodes / 2, 60) << "winch_probability 0.5";
  EXPECT_LT(min_damping, r.damping_Ns_per_m[0] + 10) << "the whole range is drawn";
  EXPECT_GT(max_damping, r.damping_Ns_per_m[1] - 10);
  const sim::SimConfig a = episode_sim_config(config, draw_episode(config, 11));
  EXPECT_EQ(sim::to_json_text(a),
            sim::to_json_text(episode_sim_config(config, draw_episode(config, 11))))
      << "the same seed, the same model";
  EXPECT_NE(a.cable.stiffness_N_per_m,
            episode_sim_config(config, draw_episode(config, 12)).cable.stiffness_N_per_m);
  for (const EpisodeSpec& v : validation_episodes(config, 8)) {
    EXPECT_FALSE(v.randomised) << "validation stays on the nominal model";
  }
}

TEST(Training, OutputDirectoryHoldsPoolCurvePlotAndCheckpoint) {
  TrainOptions o = tiny(ControllerKind::kFlop, 2, 4, 3, 2.0);
  o.command = "superball train --test";
  const std::filesystem::path dir = scratch("outputs");
  Trainer t(o);
  const RunReport r = train_into(t, dir, 2);
  const policies::PoolFile f = policies::read_pool_file(dir / "pool.json");
  EXPECT_EQ(f.metadata.origin.kind, "evolved");
  EXPECT_EQ(f.metadata.origin.command, "superball train --test");
  EXPECT_EQ(f.metadata.origin.seed, 3u);
  EXPECT_NE(f.metadata.origin.fitness_json.find("validation_fitness_m"), std::string::npos);
  EXPECT_EQ(pool_bytes(f.pool), pool_bytes(pool_from_team(r.validation.chosen.genes)));
  const std::string csv = read_text(dir / "curve.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 3) << csv;
  EXPECT_TRUE(std::filesystem::exists(dir / "checkpoint.json"));
  EXPECT_TRUE(std::filesystem::exists(dir / "result.json"));
  EXPECT_TRUE(std::filesystem::exists(dir / "curve.png")) << "gnuplot is a build dependency";

  TrainOptions s = tiny(ControllerKind::kSine, 1, 3, 2, 2.0);
  Trainer sine(s);
  train_into(sine, dir / "sine", 2);
  EXPECT_TRUE(std::filesystem::exists(dir / "sine" / "sine.json"));
}

}  // namespace
}  // namespace sb::train
