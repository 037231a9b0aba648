#pragma once
// Cooperative coevolution (paper §V), free of any physics: one population per role, random
// teams of one member from each, historical-average fitness shaping, truncation selection and
// refill by Gaussian mutation. The caller evaluates the teams; this class only keeps the books.
#include <cstdint>
#include <limits>
#include <vector>

#include "tools/train/rng.hpp"

namespace sb::train {

// One gene's range. Wrapping genes (phases) wrap around instead of clamping.
struct GeneSpec {
  double min = 0.0;
  double max = 1.0;
  bool wraps = false;
};

struct CoevolutionParams {
  int populations = 24;
  int population_size = 20;
  int teams_per_generation = 50;
  double keep_fraction = 0.5;
  // Mutation standard deviation as a fraction of each gene's range (0.1 of the 0.6-1.1 m rest
  // length range = 5 cm).
  double sigma_fraction = 0.1;
  std::vector<GeneSpec> genes;  // the same genome layout in every population
};

struct Member {
  std::vector<double> genes;
  // Fitness of every team this member has been in, in the order evaluated. Kept while it
  // survives; the shaped fitness is their mean (historical average).
  std::vector<double> history;

  bool evaluated() const { return !history.empty(); }
  // Mean of history; -infinity when never evaluated, so an untested member never outranks one
  // that has been tested.
  double shaped_fitness() const;
};

using Population = std::vector<Member>;
// member index per population
using Team = std::vector<int>;

class Coevolution {
 public:
  // Throws std::invalid_argument on inconsistent parameters.
  explicit Coevolution(CoevolutionParams params);

  // Every member drawn uniformly in its gene ranges.
  void initialise_random(TrainRng& rng);
  // Member 0 of population p is `genes[p]` exactly; the others are mutations of it.
  void initialise_around(const std::vector<std::vector<double>>& genes, TrainRng& rng);

  // teams_per_generation teams. In each population the members are dealt out in fresh random
  // permutations, so every member is in floor or ceil(teams / population_size) teams.
  std::vector<Team> form_teams(TrainRng& rng) const;

  // Appends team_fitness[t] to the history of every member of teams[t].
  void record(const std::vector<Team>& teams, const std::vector<double>& team_fitness);

  // Sorts each population by shaped fitness (stable: ties keep the older, lower index first),
  // keeps the best keep_fraction and replaces the rest by mutants of the survivors, dealt in
  // rank order (child i mutates survivor i mod kept). Survivors keep their history.
  void select_and_refill(TrainRng& rng);

  // Each population's best evaluated member (index 0 when none is evaluated).
  Team best_shaped_team() const;
  std::vector<std::vector<double>> genes_of(const Team& team) const;

  int kept_per_population() const;
  const CoevolutionParams& params() const { return params_; }
  const std::vector<Population>& populations() const { return populations_; }
  std::vector<Population>& populations() { return populations_; }

  // Gaussian mutation of every gene, then clamped (or wrapped) into its range.
  std::vector<double> mutate(const std::vector<double>& genes, TrainRng& rng) const;

 private:
  CoevolutionParams params_;
  std::vector<Population> populations_;
};

}  // namespace sb::train
