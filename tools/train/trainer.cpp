#include "tools/train/trainer.hpp"

#include <algorithm>
#include <cmath>

#include "tools/train/flop_team.hpp"
#include "tools/train/parallel.hpp"
#include "tools/train/sine_team.hpp"

namespace sb::train {
namespace {

// The stream the population RNG is seeded from; episode seeds use the run seed directly.
constexpr std::uint64_t kPopulationStream = 0x706f70;  // "pop"

// A simulation that blows up must lose, not poison every mean it enters.
constexpr double kNonFiniteFitness_m = -1000.0;

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace

CoevolutionParams coevolution_params(const TrainOptions& o) {
  CoevolutionParams p;
  p.populations = topo::kCables;
  p.population_size = o.population;
  p.teams_per_generation = o.teams;
  p.keep_fraction = o.keep_fraction;
  p.sigma_fraction = o.sigma_fraction;
  p.genes = o.controller == ControllerKind::kFlop ? flop_gene_specs() : sine_gene_specs(o.sine);
  return p;
}

TeamResult evaluate_team(const TrainOptions& options, const TeamGenes& genes,
                         const EpisodeSpec& spec) {
  TeamResult r =
      options.controller == ControllerKind::kFlop
          ? evaluate_flop_episode(pool_from_team(genes), options.episode, spec)
          : evaluate_sine_episode(sine_from_team(genes, options.sine), options.episode, spec);
  if (!std::isfinite(r.fitness_m)) r.fitness_m = kNonFiniteFitness_m;
  return r;
}

Trainer::Trainer(TrainOptions options)
    : options_(std::move(options)), coevolution_(coevolution_params(options_)) {
  options_.validate();
  state_.rng = TrainRng(sim::mix_seed(options_.seed, kPopulationStream));
  if (options_.initial_team.empty()) {
    coevolution_.initialise_random(state_.rng);
  } else {
    coevolution_.initialise_around(options_.initial_team, state_.rng);
  }
}

Trainer::Trainer(TrainOptions options, TrainState state)
    : options_(std::move(options)),
      coevolution_(coevolution_params(options_)),
      state_(std::move(state)) {
  options_.validate();
  const CoevolutionParams& p = coevolution_.params();
  if (state_.populations.size() != static_cast<std::size_t>(p.populations)) {
    throw std::invalid_argument("checkpoint: wrong number of populations");
  }
  for (const Population& pop : state_.populations) {
    if (pop.size() != static_cast<std::size_t>(p.population_size)) {
      throw std::invalid_argument("checkpoint: a population has the wrong size");
    }
    for (const Member& m : pop) {
      if (m.genes.size() != p.genes.size()) {
        throw std::invalid_argument("checkpoint: a member has the wrong gene count");
      }
    }
  }
  coevolution_.populations() = std::move(state_.populations);
  state_.populations.clear();
}

TrainState Trainer::state() const {
  TrainState s = state_;
  s.populations = coevolution_.populations();
  return s;
}

GenerationStats Trainer::run_generation(int threads, const EpisodeDone& on_episode) {
  const int generation = state_.generations_done;
  const std::vector<Team> teams = coevolution_.form_teams(state_.rng);
  const int n = static_cast<int>(teams.size());
  std::vector<TeamResult> results(teams.size());
  std::vector<TeamGenes> genes(teams.size());
  for (std::size_t t = 0; t < teams.size(); ++t) genes[t] = coevolution_.genes_of(teams[t]);
  parallel_for(
      n, threads,
      [&](int t) {
        const std::uint64_t seed = episode_seed(
            options_.seed, static_cast<std::uint64_t>(generation), static_cast<std::uint64_t>(t));
        results[static_cast<std::size_t>(t)] = evaluate_team(
            options_, genes[static_cast<std::size_t>(t)], draw_episode(options_.episode, seed));
      },
      [&](int done) {
        if (on_episode) on_episode(done, n);
      });

  std::vector<double> fitness(teams.size());
  for (std::size_t t = 0; t < teams.size(); ++t) fitness[t] = results[t].fitness_m;
  coevolution_.record(teams, fitness);

  GenerationStats g;
  g.generation = generation;
  g.episodes = (state_.curve.empty() ? 0 : state_.curve.back().episodes) + n;
  std::size_t best = 0;
  double sum = 0.0;
  for (std::size_t t = 0; t < fitness.size(); ++t) {
    sum += fitness[t];
    if (fitness[t] > fitness[best]) best = t;
  }
  g.best_fitness_m = fitness[best];
  g.mean_fitness_m = sum / static_cast<double>(fitness.size());
  g.median_fitness_m = median(fitness);
  g.best_speed_m_per_min = results[best].speed_m_per_min;
  if (fitness[best] > state_.best_seen.fitness_m) {
    state_.best_seen = {genes[best], fitness[best], generation, static_cast<int>(best)};
  }

  coevolution_.select_and_refill(state_.rng);
  state_.curve.push_back(g);
  ++state_.generations_done;
  return g;
}

Validation Trainer::validate(int threads, const EpisodeDone& on_episode) const {
  const std::vector<EpisodeSpec> specs =
      validation_episodes(options_.episode, options_.validation_episodes);
  std::vector<Candidate> candidates(2);
  candidates[0].name = "best-shaped";
  candidates[0].genes = coevolution_.genes_of(coevolution_.best_shaped_team());
  candidates[1].name = "best-seen";
  candidates[1].genes =
      state_.best_seen.genes.empty() ? candidates[0].genes : state_.best_seen.genes;
  const int per = static_cast<int>(specs.size());
  const int n = 2 * per;
  std::vector<TeamResult> results(static_cast<std::size_t>(n));
  parallel_for(
      n, threads,
      [&](int i) {
        results[static_cast<std::size_t>(i)] =
            evaluate_team(options_, candidates[static_cast<std::size_t>(i / per)].genes,
                          specs[static_cast<std::size_t>(i % per)]);
      },
      [&](int done) {
        if (on_episode) on_episode(done, n);
      });
  for (std::size_t c = 0; c < candidates.size(); ++c) {
    Candidate& cand = candidates[c];
    cand.episodes.assign(results.begin() + static_cast<std::ptrdiff_t>(c) * per,
                         results.begin() + static_cast<std::ptrdiff_t>(c + 1) * per);
    for (const TeamResult& r : cand.episodes) {
      cand.fitness_m += r.fitness_m / per;
      cand.speed_m_per_min += r.speed_m_per_min / per;
    }
  }
  const bool seen_wins = candidates[1].fitness_m > candidates[0].fitness_m;
  return {seen_wins ? candidates[1] : candidates[0], seen_wins ? candidates[0] : candidates[1]};
}

}  // namespace sb::train
