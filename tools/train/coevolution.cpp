#include "tools/train/coevolution.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>

namespace sb::train {

double Member::shaped_fitness() const {
  if (history.empty()) return -std::numeric_limits<double>::infinity();
  double sum = 0.0;
  for (double f : history) sum += f;
  return sum / static_cast<double>(history.size());
}

Coevolution::Coevolution(CoevolutionParams params) : params_(std::move(params)) {
  if (params_.populations < 1) throw std::invalid_argument("populations must be >= 1");
  if (params_.population_size < 2) throw std::invalid_argument("population size must be >= 2");
  if (params_.teams_per_generation < 1) throw std::invalid_argument("teams must be >= 1");
  if (!(params_.keep_fraction > 0.0 && params_.keep_fraction < 1.0)) {
    throw std::invalid_argument("keep fraction must be in (0, 1)");
  }
  if (!(params_.sigma_fraction >= 0.0)) throw std::invalid_argument("sigma must be >= 0");
  if (params_.genes.empty()) throw std::invalid_argument("a genome needs at least one gene");
  for (const GeneSpec& g : params_.genes) {
    if (!(g.max > g.min)) throw std::invalid_argument("a gene range must have max > min");
  }
  populations_.assign(static_cast<std::size_t>(params_.populations),
                      Population(static_cast<std::size_t>(params_.population_size)));
}

int Coevolution::kept_per_population() const {
  const int kept = static_cast<int>(std::lround(params_.keep_fraction * params_.population_size));
  return std::clamp(kept, 1, params_.population_size - 1);
}

void Coevolution::initialise_random(TrainRng& rng) {
  for (Population& pop : populations_) {
    for (Member& m : pop) {
      m.history.clear();
      m.genes.clear();
      for (const GeneSpec& g : params_.genes) m.genes.push_back(rng.uniform(g.min, g.max));
    }
  }
}

void Coevolution::initialise_around(const std::vector<std::vector<double>>& genes, TrainRng& rng) {
  if (genes.size() != populations_.size()) {
    throw std::invalid_argument("initial genes: one genome per population expected");
  }
  for (std::size_t p = 0; p < populations_.size(); ++p) {
    if (genes[p].size() != params_.genes.size()) {
      throw std::invalid_argument("initial genes: population " + std::to_string(p) +
                                  " has the wrong gene count");
    }
    for (std::size_t i = 0; i < populations_[p].size(); ++i) {
      Member& m = populations_[p][i];
      m.history.clear();
      m.genes = i == 0 ? genes[p] : mutate(genes[p], rng);
    }
  }
}

std::vector<Team> Coevolution::form_teams(TrainRng& rng) const {
  const auto teams = static_cast<std::size_t>(params_.teams_per_generation);
  std::vector<Team> out(teams, Team(populations_.size()));
  std::vector<int> deal;
  for (std::size_t p = 0; p < populations_.size(); ++p) {
    const int n = static_cast<int>(populations_[p].size());
    deal.clear();
    // Whole shuffled permutations back to back; only the last is cut short, so usage counts
    // differ by at most one.
    while (deal.size() < teams) {
      std::vector<int> perm(static_cast<std::size_t>(n));
      std::iota(perm.begin(), perm.end(), 0);
      rng.shuffle(perm);
      deal.insert(deal.end(), perm.begin(), perm.end());
    }
    for (std::size_t t = 0; t < teams; ++t) out[t][p] = deal[t];
  }
  return out;
}

void Coevolution::record(const std::vector<Team>& teams, const std::vector<double>& team_fitness) {
  if (teams.size() != team_fitness.size()) {
    throw std::invalid_argument("record: one fitness per team expected");
  }
  for (std::size_t t = 0; t < teams.size(); ++t) {
    for (std::size_t p = 0; p < populations_.size(); ++p) {
      populations_[p].at(static_cast<std::size_t>(teams[t][p])).history.push_back(team_fitness[t]);
    }
  }
}

std::vector<double> Coevolution::mutate(const std::vector<double>& genes, TrainRng& rng) const {
  std::vector<double> out = genes;
  for (std::size_t k = 0; k < out.size(); ++k) {
    const GeneSpec& g = params_.genes[k];
    const double range = g.max - g.min;
    double x = out[k] + params_.sigma_fraction * range * rng.normal();
    if (g.wraps) {
      x = g.min + std::fmod(std::fmod(x - g.min, range) + range, range);
    } else {
      x = std::clamp(x, g.min, g.max);
    }
    out[k] = x;
  }
  return out;
}

namespace {

// Member indices, best shaped fitness first; ties keep the lower index first.
std::vector<int> ranking(const Population& pop) {
  std::vector<double> shaped(pop.size());
  for (std::size_t i = 0; i < pop.size(); ++i) shaped[i] = pop[i].shaped_fitness();
  std::vector<int> order(pop.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    return shaped[static_cast<std::size_t>(a)] > shaped[static_cast<std::size_t>(b)];
  });
  return order;
}

}  // namespace

void Coevolution::select_and_refill(TrainRng& rng) {
  const auto kept = static_cast<std::size_t>(kept_per_population());
  for (Population& pop : populations_) {
    const std::vector<int> order = ranking(pop);
    Population next;
    next.reserve(pop.size());
    for (std::size_t r = 0; r < kept; ++r) next.push_back(pop[static_cast<std::size_t>(order[r])]);
    for (std::size_t i = kept; i < pop.size(); ++i) {
      Member child;
      child.genes = mutate(next[(i - kept) % kept].genes, rng);
      next.push_back(std::move(child));
    }
    pop = std::move(next);
  }
}

Team Coevolution::best_shaped_team() const {
  Team team(populations_.size(), 0);
  for (std::size_t p = 0; p < populations_.size(); ++p) team[p] = ranking(populations_[p])[0];
  return team;
}

std::vector<std::vector<double>> Coevolution::genes_of(const Team& team) const {
  std::vector<std::vector<double>> out;
  out.reserve(team.size());
  for (std::size_t p = 0; p < populations_.size(); ++p) {
    out.push_back(populations_[p].at(static_cast<std::size_t>(team[p])).genes);
  }
  return out;
}

}  // namespace sb::train
