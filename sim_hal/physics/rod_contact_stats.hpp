#pragma once
// Per-run statistics of how close the rods came to each other, measured on the rod axes.
#include <cstdint>
#include <limits>

namespace sb::sim {

struct RodContactStats {
  // Physics steps after which some rod pair was in contact (clearance below
  // RodClearanceMonitor::kContactClearance_m).
  std::uint64_t contacts = 0;
  // Smallest axis-to-axis distance of any rod pair minus two rod radii over the run; negative
  // when two rods interpenetrate.
  double min_clearance_m = std::numeric_limits<double>::infinity();
};

}  // namespace sb::sim
