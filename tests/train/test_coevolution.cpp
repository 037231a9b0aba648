// The coevolution bookkeeping on synthetic fitness (no physics): team assignment, historical-
// average shaping across generations, truncation selection, mutation ranges, RNG checkpointing.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>

#include "tools/train/coevolution.hpp"

namespace sb::train {
namespace {

CoevolutionParams params(int pops, int size, int teams) {
  CoevolutionParams p;
  p.populations = pops;
  p.population_size = size;
  p.teams_per_generation = teams;
  p.genes = {{.min = 0.6, .max = 1.1}, {.min = 0.6, .max = 1.1}};
  return p;
}

TEST(Coevolution, EveryMemberIsInFloorOrCeilOfTeamsOverSizeTeams) {
  Coevolution co(params(24, 20, 50));
  TrainRng rng(5);
  co.initialise_random(rng);
  const std::vector<Team> teams = co.form_teams(rng);
  ASSERT_EQ(teams.size(), 50u);
  for (int p = 0; p < 24; ++p) {
    std::map<int, int> uses;
    for (const Team& t : teams) {
      ASSERT_GE(t[p], 0);
      ASSERT_LT(t[p], 20);
      ++uses[t[p]];
    }
    ASSERT_EQ(uses.size(), 20u) << "population " << p << ": a member was never used";
    for (const auto& [member, n] : uses) {
      EXPECT_TRUE(n == 2 || n == 3) << "population " << p << " member " << member << ": " << n;
    }
  }
}

TEST(Coevolution, TeamsDifferBetweenPopulationsAndGenerations) {
  Coevolution co(params(24, 20, 50));
  TrainRng rng(5);
  co.initialise_random(rng);
  const std::vector<Team> a = co.form_teams(rng);
  const std::vector<Team> b = co.form_teams(rng);
  EXPECT_NE(a, b);
  int same_column = 0;
  for (const Team& t : a) same_column += t[0] == t[1] ? 1 : 0;
  EXPECT_LT(same_column, 50) << "populations must be dealt independently";
}

TEST(Coevolution, ShapedFitnessIsTheMeanOfEveryTeamEverJoinedAcrossGenerations) {
  Coevolution co(params(2, 4, 4));
  TrainRng rng(1);
  co.initialise_random(rng);
  // Generation 1: hand-made teams, member 0 of population 0 in teams 0 and 1.
  const std::vector<Team> teams{{0, 0}, {0, 1}, {1, 2}, {2, 3}};
  co.record(teams, {4.0, 2.0, 1.0, -1.0});
  EXPECT_DOUBLE_EQ(co.populations()[0][0].shaped_fitness(), 3.0);
  EXPECT_DOUBLE_EQ(co.populations()[1][1].shaped_fitness(), 2.0);
  EXPECT_FALSE(co.populations()[0][3].evaluated());
  EXPECT_EQ(co.populations()[0][3].shaped_fitness(), -std::numeric_limits<double>::infinity());

  const std::vector<double> best_genes = co.populations()[0][0].genes;
  co.select_and_refill(rng);
  // Kept in rank order: member 0 (3.0) then member 1 (1.0); the other two are new.
  const Population& p0 = co.populations()[0];
  EXPECT_EQ(p0[0].genes, best_genes);
  EXPECT_EQ(p0[0].history, (std::vector<double>{4.0, 2.0}));
  EXPECT_EQ(p0[1].history, (std::vector<double>{1.0}));
  EXPECT_FALSE(p0[2].evaluated());
  EXPECT_FALSE(p0[3].evaluated());

  // Generation 2: the survivor's history keeps growing; its shaped fitness is over all three.
  co.record({{0, 0}}, {0.0});
  EXPECT_DOUBLE_EQ(co.populations()[0][0].shaped_fitness(), 2.0);
}

TEST(Coevolution, SelectionKeepsTheBetterHalfAndRefillsWithMutantsOfIt) {
  CoevolutionParams p = params(1, 10, 10);
  p.sigma_fraction = 0.05;
  Coevolution co(p);
  TrainRng rng(9);
  co.initialise_random(rng);
  std::vector<Team> teams;
  std::vector<double> fitness;
  for (int i = 0; i < 10; ++i) {
    teams.push_back({i});
    fitness.push_back(co.populations()[0][static_cast<std::size_t>(i)].genes[0]);  // higher wins
  }
  std::vector<double> sorted = fitness;
  std::sort(sorted.rbegin(), sorted.rend());
  co.record(teams, fitness);
  co.select_and_refill(rng);
  const Population& pop = co.populations()[0];
  ASSERT_EQ(pop.size(), 10u);
  ASSERT_EQ(co.kept_per_population(), 5);
  for (int r = 0; r < 5; ++r) {
    EXPECT_EQ(pop[static_cast<std::size_t>(r)].genes[0], sorted[static_cast<std::size_t>(r)]);
    EXPECT_TRUE(pop[static_cast<std::size_t>(r)].evaluated());
  }
  for (int i = 5; i < 10; ++i) {
    const Member& child = pop[static_cast<std::size_t>(i)];
    EXPECT_FALSE(child.evaluated());
    const Member& parent = pop[static_cast<std::size_t>(i - 5)];
    // A mutant of its parent: close (5 sigma of 2.5 cm), not equal, inside the range.
    EXPECT_NE(child.genes, parent.genes);
    EXPECT_LT(std::abs(child.genes[0] - parent.genes[0]), 5 * 0.05 * 0.5);
    EXPECT_GE(child.genes[0], 0.6);
    EXPECT_LE(child.genes[0], 1.1);
  }
}

TEST(Coevolution, MutationClampsAndWraps) {
  CoevolutionParams p = params(1, 2, 1);
  p.genes = {{.min = 0.6, .max = 1.1}, {.min = 0.0, .max = 2 * std::numbers::pi, .wraps = true}};
  p.sigma_fraction = 1.0;  // huge: most draws leave the range
  Coevolution co(p);
  TrainRng rng(3);
  int clamped = 0;
  for (int i = 0; i < 2000; ++i) {
    const std::vector<double> g = co.mutate({1.1, 6.2}, rng);
    ASSERT_GE(g[0], 0.6);
    ASSERT_LE(g[0], 1.1);
    ASSERT_GE(g[1], 0.0);
    ASSERT_LT(g[1], 2 * std::numbers::pi);
    clamped += g[0] == 1.1 ? 1 : 0;
  }
  EXPECT_GT(clamped, 500) << "half the draws from the top edge go above it and clamp";
}

// The whole machinery on a separable synthetic task: team fitness = -sum_p (gene_p - target_p)^2.
// Cooperative coevolution with shaping must drive every population to its target.
TEST(Coevolution, SolvesASyntheticTeamTask) {
  CoevolutionParams p = params(24, 20, 50);
  p.genes = {{.min = 0.6, .max = 1.1}};
  p.sigma_fraction = 0.05;
  Coevolution co(p);
  TrainRng rng(11);
  co.initialise_random(rng);
  auto target = [](std::size_t pop) { return 0.65 + 0.4 * static_cast<double>(pop) / 23.0; };
  auto team_fitness = [&](const std::vector<std::vector<double>>& genes) {
    double f = 0.0;
    for (std::size_t k = 0; k < genes.size(); ++k) f -= std::pow(genes[k][0] - target(k), 2);
    return f;
  };
  const double start = team_fitness(co.genes_of(co.form_teams(rng)[0]));
  for (int gen = 0; gen < 40; ++gen) {
    const std::vector<Team> teams = co.form_teams(rng);
    std::vector<double> fitness;
    fitness.reserve(teams.size());
    for (const Team& t : teams) fitness.push_back(team_fitness(co.genes_of(t)));
    co.record(teams, fitness);
    co.select_and_refill(rng);
  }
  const std::vector<std::vector<double>> best = co.genes_of(co.best_shaped_team());
  EXPECT_GT(team_fitness(best), start / 20.0);
  // Shaping is noisy (a member's score includes its teammates'), so single populations may lag;
  // on average every one must have found its target.
  double mean_error = 0.0;
  for (std::size_t k = 0; k < best.size(); ++k) {
    EXPECT_NEAR(best[k][0], target(k), 0.1) << "population " << k;
    mean_error += std::abs(best[k][0] - target(k)) / static_cast<double>(best.size());
  }
  EXPECT_LT(mean_error, 0.03);
}

TEST(Coevolution, SameSeedSameEverything) {
  auto run = [] {
    Coevolution co(params(24, 6, 9));
    TrainRng rng(77);
    co.initialise_random(rng);
    for (int gen = 0; gen < 3; ++gen) {
      const std::vector<Team> teams = co.form_teams(rng);
      std::vector<double> fitness;
      fitness.reserve(teams.size());
      for (const Team& t : teams) fitness.push_back(co.genes_of(t)[3][0]);
      co.record(teams, fitness);
      co.select_and_refill(rng);
    }
    return co.genes_of(co.best_shaped_team());
  };
  EXPECT_EQ(run(), run());
}

TEST(TrainRng, StateTextRoundTripsExactly) {
  TrainRng a(42);
  for (int i = 0; i < 1000; ++i) a.normal();
  TrainRng b(0);
  b.set_state_text(a.state_text());
  EXPECT_TRUE(a == b);
  for (int i = 0; i < 100; ++i) ASSERT_EQ(a.normal(), b.normal());
  EXPECT_THROW(b.set_state_text("not a state"), std::runtime_error);
}

TEST(TrainRng, BelowIsUniformEnough) {
  TrainRng rng(1);
  std::vector<int> count(5, 0);
  for (int i = 0; i < 50000; ++i) ++count[static_cast<std::size_t>(rng.below(5))];
  for (int c : count) EXPECT_NEAR(c, 10000, 500);
}

}  // namespace
}  // namespace sb::train
