#pragma once
// The sine baseline as a coevolution team: one member per muscle, genes
// {offset_m, amplitude_m, phase_rad, frequency_hz}. Fitness is the horizontal distance travelled
// in any direction, as the paper scores the baseline (§VI).
#include <cstdint>
#include <vector>

#include "tools/train/coevolution.hpp"
#include "tools/train/episode_spec.hpp"
#include "tools/train/sine_driver.hpp"
#include "tools/train/team_result.hpp"

namespace sb::train {

struct SineRanges {
  double max_amplitude_m = 0.25;  // half the 0.6-1.1 m range: a wave can sweep all of it
  double min_frequency_hz = 0.05;
  double max_frequency_hz = 1.0;
  // > 0: every muscle uses this frequency and the frequency gene is ignored.
  double shared_frequency_hz = 0.0;
};

std::vector<GeneSpec> sine_gene_specs(const SineRanges& ranges);
SineController sine_from_team(const std::vector<std::vector<double>>& team_genes,
                              const SineRanges& ranges);

// One episode; pure (the goal direction of the spec is unused: the baseline has no goal).
TeamResult evaluate_sine_episode(const SineController& controller, const EpisodeConfig& config,
                                 const EpisodeSpec& spec);

}  // namespace sb::train
