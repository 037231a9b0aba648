#pragma once
// The receive discipline's counts of a node (StrutTelemetry) and its port, for strut-fw's stats.
#include <cstdint>

#include "firmware/app/run_stats.hpp"
#include "firmware/strut_node.hpp"

namespace sb::fw::app {

inline ReceiveStats receive_stats(const StrutTelemetry& t, std::uint64_t rx_left_over) {
  return {.rx_left_over = rx_left_over,
          .rx_bound_cycles = t.rx_bound_cycles,
          .rx_out_of_range = t.rx_out_of_range,
          .status_sequence_jumps = t.peer_status_sequence.jumps,
          .status_sequence_repeats = t.peer_status_sequence.repeats,
          .status_sequence_behind = t.peer_status_sequence.behind,
          .goal_sequence_jumps = t.goal_sequence.jumps,
          .goal_sequence_repeats = t.goal_sequence.repeats,
          .goal_sequence_behind = t.goal_sequence.behind,
          .goal_rate_refused = t.goal_rate_refused,
          .estop_sequence_jumps = t.estop_sequence.jumps,
          .estop_sequence_repeats = t.estop_sequence.repeats,
          .command_rate_refused = t.command_rate_refused,
          .pool_query_rate_refused = t.pool_query_rate_refused,
          .duplicate_id_frames = t.duplicate_id_frames,
          .duplicate_id = t.duplicate_id};
}

}  // namespace sb::fw::app
