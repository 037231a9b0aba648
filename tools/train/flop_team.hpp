#pragma once
// Flop and roll: a team is a policy pool (one member = one role's two target rest lengths), run
// through the real firmware of the six boards against the virtual robot (sim::run_closed_loop).
#include <cstdint>
#include <vector>

#include "firmware/control/pool.hpp"
#include "tools/train/coevolution.hpp"
#include "tools/train/episode_spec.hpp"
#include "tools/train/team_result.hpp"

namespace sb::train {

// Genes of one role: {closed-state target, open-state target}, metres, within the firmware's
// rest-length limits.
std::vector<GeneSpec> flop_gene_specs();

// The pool a team stands for, quantised as the firmware stores it (make_pool), so the pool
// that is evaluated is exactly the one a file or a board holds.
fw::Pool pool_from_team(const std::vector<std::vector<double>>& team_genes);
std::vector<std::vector<double>> team_from_pool(const fw::Pool& pool);

// One episode; a pure function of its arguments (no global state, any thread, any machine).
TeamResult evaluate_flop_episode(const fw::Pool& pool, const EpisodeConfig& config,
                                 const EpisodeSpec& spec);
inline TeamResult evaluate_flop_team(const fw::Pool& pool, const EpisodeConfig& config,
                                     std::uint64_t episode_seed) {
  return evaluate_flop_episode(pool, config, draw_episode(config, episode_seed));
}

}  // namespace sb::train
