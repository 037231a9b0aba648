#include "tools/train/sine_team.hpp"

#include <numbers>
#include <stdexcept>

#include "firmware/config.hpp"

namespace sb::train {

std::vector<GeneSpec> sine_gene_specs(const SineRanges& ranges) {
  const fw::RestLengthLimits limits;
  return {
      {.min = limits.min_m, .max = limits.max_m, .wraps = false},
      {.min = 0.0, .max = ranges.max_amplitude_m, .wraps = false},
      {.min = 0.0, .max = 2.0 * std::numbers::pi, .wraps = true},
      {.min = ranges.min_frequency_hz, .max = ranges.max_frequency_hz, .wraps = false},
  };
}

SineController sine_from_team(const std::vector<std::vector<double>>& team_genes,
                              const SineRanges& ranges) {
  if (team_genes.size() != static_cast<std::size_t>(topo::kCables)) {
    throw std::invalid_argument("a sine team needs one member per muscle (24)");
  }
  SineController c{};
  for (std::size_t i = 0; i < c.size(); ++i) {
    const std::vector<double>& g = team_genes[i];
    c[i] = {.offset_m = g.at(0),
            .amplitude_m = g.at(1),
            .phase_rad = g.at(2),
            .frequency_hz = ranges.shared_frequency_hz > 0 ? ranges.shared_frequency_hz : g.at(3)};
  }
  return c;
}

TeamResult evaluate_sine_episode(const SineController& controller, const EpisodeConfig& config,
                                 const EpisodeSpec& spec) {
  const SineRun run = run_sine(controller, episode_sim_config(config, spec), spec.seed,
                               config.settle_s, config.duration_s);
  TeamResult r;
  r.fitness_m = run.displacement_m;
  r.speed_m_per_min = run.duration_s > 0 ? run.displacement_m / (run.duration_s / 60.0) : 0.0;
  r.displacement_m = run.displacement_m;
  r.flops = run.flops;
  r.max_tension_N = run.max_tension_N;
  return r;
}

}  // namespace sb::train
