#pragma once
// The agents: muscle i in flop state s plays role F(s, i) and commands that role's target from the
// pool entry of s's kind, within the firmware's rest-length limits.
#include <array>

#include "firmware/config.hpp"
#include "firmware/control/pool.hpp"
#include "firmware/pooling/pooling_table.hpp"
#include "firmware/topology/ownership.hpp"

namespace sb::fw {

inline float clamp_rest_length(float length_m, const RestLengthLimits& limits) {
  if (!(length_m >= limits.min_m)) return limits.min_m;  // NaN goes to the short end too
  return length_m > limits.max_m ? limits.max_m : length_m;
}

inline float agent_target_m(const Pool& pool, int state, int muscle,
                            const RestLengthLimits& limits) {
  const int kind = static_cast<int>(pool::kind_of_state(state));
  return clamp_rest_length(pool.targets_m[kind][pool::role_of(state, muscle)], limits);
}

using StrutTargets = std::array<float, topo::kMusclesPerStrut>;

// The four targets of a strut's muscles, in topo::kStrutMuscles[strut] order.
inline StrutTargets strut_targets_m(const Pool& pool, int state, int strut,
                                    const RestLengthLimits& limits) {
  StrutTargets out{};
  for (int k = 0; k < topo::kMusclesPerStrut; ++k) {
    out[k] = agent_target_m(pool, state, topo::kStrutMuscles[strut][k], limits);
  }
  return out;
}

}  // namespace sb::fw
