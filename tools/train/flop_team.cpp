#include "tools/train/flop_team.hpp"

#include <cmath>
#include <stdexcept>

#include "firmware/config.hpp"
#include "sim_hal/lockstep/lockstep_runner.hpp"

namespace sb::train {

std::vector<GeneSpec> flop_gene_specs() {
  const fw::RestLengthLimits limits;
  const GeneSpec g{.min = limits.min_m, .max = limits.max_m, .wraps = false};
  return {g, g};
}

fw::Pool pool_from_team(const std::vector<std::vector<double>>& team_genes) {
  if (team_genes.size() != static_cast<std::size_t>(topo::kCables)) {
    throw std::invalid_argument("a flop team needs one member per role (24)");
  }
  fw::PoolTargets targets{};
  for (std::size_t role = 0; role < team_genes.size(); ++role) {
    for (std::size_t kind = 0; kind < targets.size(); ++kind) {
      targets[kind][role] = static_cast<float>(team_genes[role].at(kind));
    }
  }
  return fw::make_pool(1, targets);
}

std::vector<std::vector<double>> team_from_pool(const fw::Pool& pool) {
  std::vector<std::vector<double>> out(static_cast<std::size_t>(topo::kCables));
  for (std::size_t role = 0; role < out.size(); ++role) {
    for (const auto& kind : pool.targets_m) out[role].push_back(static_cast<double>(kind[role]));
  }
  return out;
}

TeamResult evaluate_flop_episode(const fw::Pool& pool, const EpisodeConfig& config,
                                 const EpisodeSpec& spec) {
  sim::RunOptions o;
  o.sim = episode_sim_config(config, spec);
  o.pool = pool;
  o.targets = {{config.goal_distance_m * std::cos(spec.goal_angle_rad),
                config.goal_distance_m * std::sin(spec.goal_angle_rad)}};
  o.duration_s = config.duration_s;
  o.settle_s = config.settle_s;
  o.seed = spec.seed;
  if (config.jitter) sim::apply_jitter(o);
  const sim::RunSummary s = sim::run_closed_loop(o);
  TeamResult r;
  r.fitness_m = flop_fitness_m(s.progress_toward_goal_m, s.share_over_stall_tension,
                               config.penalise_over_stall);
  if (config.penalise_stops) {
    r.fitness_m = stop_penalised_m(r.fitness_m, s.figures.stops.longest_without_state_change_s,
                                   config.stop_penalty_bound_s);
  }
  if (config.penalise_unknown) {
    r.fitness_m =
        unknown_penalised_m(r.fitness_m, s.figures.stops.unknown_state_s, config.duration_s);
  }
  r.speed_m_per_min = s.speed_toward_goal_m_per_min;
  r.progress_toward_goal_m = s.progress_toward_goal_m;
  r.displacement_m = s.displacement_m;
  r.flops = s.flops;
  r.max_tension_N = s.max_tension_N;
  r.share_over_stall_tension = s.share_over_stall_tension;
  r.has_figures = true;
  r.figures = s.figures;
  return r;
}

}  // namespace sb::train
