// The closed loop (six StrutNodes, the bus with its encode/decode and bus-load accounting, the
// navigator) is what training and the experiments run, so it must stay within 20 % of the bare
// virtual robot's real-time factor (`superball sim bench`). Wall-clock, so it only means something
// in an optimised build without sanitizers, and ctest runs it alone (RUN_SERIAL). The two are
// timed in interleaved pairs and the median ratio is judged, so a noisy neighbour slows both.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <vector>

#include "policies/generated_pool.hpp"
#include "sim_hal/episode/episode.hpp"
#include "sim_hal/lockstep/lockstep_runner.hpp"

namespace sb::sim {
namespace {

constexpr double kDuration_s = 20.0;
constexpr int kPairs = 7;
constexpr double kMinRatio = 0.8;

// Timed like `superball run`: construction included. Settling is physics alone, so it is kept
// short to time the whole loop.
double closed_loop_real_time_factor(std::uint64_t seed) {
  RunOptions o;
  o.pool = policies::kBuiltinPool;
  o.duration_s = kDuration_s;
  o.settle_s = 0.01;
  o.seed = seed;
  const auto t0 = std::chrono::steady_clock::now();
  const RunSummary s = run_closed_loop(o);
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_GT(s.flops, 0) << "the loop must be rolling, not idling";
  return (o.settle_s + s.duration_s) / wall_s;
}

TEST(ClosedLoopSpeed, WithinTwentyPercentOfTheBareVirtualRobot) {
#if !SB_OPTIMISED_BUILD
  GTEST_SKIP() << "wall-clock figure: needs an optimised build without sanitizers";
#endif
  std::vector<double> ratios;
  for (int k = 0; k < kPairs; ++k) {
    const double bench = run_bench(SimConfig{}, kDuration_s, 1).real_time_factor;
    const double loop = closed_loop_real_time_factor(1);
    ratios.push_back(loop / bench);
    std::printf("pair %d: bench %.0fx, closed loop %.0fx, ratio %.3f\n", k, bench, loop,
                loop / bench);
  }
  std::sort(ratios.begin(), ratios.end());
  const double median = ratios[ratios.size() / 2];
  std::printf("median closed-loop / bench real-time factor: %.3f\n", median);
  EXPECT_GE(median, kMinRatio);
}

}  // namespace
}  // namespace sb::sim
