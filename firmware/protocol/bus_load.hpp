#pragma once
// Worst-case bus load of the periodic traffic in kMessages, so the table itself can be checked
// against the 50 % budget of the design.
#include "firmware/protocol/message_table.hpp"

namespace sb::fw::proto {

inline constexpr double kBitrate_bps = 1'000'000.0;

// A classic base-format frame: 47 framing bits (incl. 3 intermission) + data, plus the worst-case
// stuff bits over the 34 + 8*dlc bits that stuffing applies to.
constexpr int worst_case_frame_bits(int dlc) {
  return 47 + 8 * dlc + (34 + 8 * dlc - 1) / 4;
}

constexpr double periodic_bits_per_s(const MessageDesc& m) {
  if (m.period_ms == 0) return 0.0;
  return m.node_count * worst_case_frame_bits(m.dlc) * (1000.0 / m.period_ms);
}

// Heartbeats are counted for every node slot even though only a few nodes send them.
constexpr double periodic_bus_load(double bitrate_bps = kBitrate_bps) {
  double bits = 0.0;
  for (const MessageDesc& m : kMessages) bits += periodic_bits_per_s(m);
  return bits / bitrate_bps;
}

}  // namespace sb::fw::proto
