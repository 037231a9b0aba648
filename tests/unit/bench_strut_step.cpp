// The control step's cost on this machine, or under qemu-user for a board image: one StrutNode
// on fakes rolling over every face (five peers' status frames every cycle, a goal every 100 ms),
// step() alone timed with the monotonic clock. Run by hand (docs/RESULTS.md), not a test:
//   bench_strut_step [STEPS [QUERIES]]  e.g. qemu-aarch64 -L /usr/aarch64-linux-gnu
//                                          -E LD_LIBRARY_PATH=/lib
//                                          build/arm64/tests/bench_strut_step
// QUERIES (default 0): pool_query frames addressed to the board in every cycle, a flood.
#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "firmware/protocol/message_table.hpp"
#include "tests/unit/strut_bench.hpp"

int main(int argc, char** argv) {
  using namespace sb::fw;
  namespace topo = sb::topo;
  using Clock = std::chrono::steady_clock;
  const long steps = argc > 1 ? std::atol(argv[1]) : 20'000;
  const long queries = argc > 2 ? std::atol(argv[2]) : 0;
  if (steps <= 0 || queries < 0) {
    std::fprintf(stderr,
                 "bench_strut_step: STEPS must be a positive number, QUERIES not negative\n");
    return 2;
  }
  test::StrutBench b(3);
  b.node.init();
  b.set_goal({1.0f, 0.0f, 0.0f});
  // Cycles before the clock starts: boot hold, first decisions, the code warm (or translated).
  constexpr int kWarmupCycles = 500;
  b.cycle(kWarmupCycles);
  std::vector<double> step_us;
  step_us.reserve(static_cast<std::size_t>(steps));
  const int me = b.node.strut_id();
  const std::uint64_t cycle_us = FirmwareConfig{}.cycle_period_us;
  const long goal_every = static_cast<long>(
      std::uint64_t{proto::message(proto::MsgId::kGoal).period_ms} * 1000u / cycle_us);
  std::array<std::uint8_t, topo::kRods> peer_sequence{};
  std::uint8_t goal_sequence = 0;
  for (long i = 0; i < steps; ++i) {
    const int face = static_cast<int>((i / 50) % topo::kFaces);  // a new face every 0.5 s
    const unsigned contacts = topo::face_node_mask(face);
    for (int r = 0; r < topo::kRods; ++r) {
      if (r == me) continue;
      proto::StrutStatusMsg s;
      s.strut = r;
      s.contact_lo = ((contacts >> (2 * r)) & 1u) != 0;
      s.contact_hi = ((contacts >> (2 * r + 1)) & 1u) != 0;
      s.contact_valid = true;
      s.drives_settled = true;
      s.sequence = peer_sequence[static_cast<std::size_t>(r)]++;
      b.push_msg(s);
    }
    if (i % goal_every == 0) {
      b.push_msg(proto::GoalMsg{
          .direction_body = {1.0f, 0.0f, 0.0f}, .sequence = goal_sequence++, .valid = true});
    }
    for (long q = 0; q < queries; ++q) {
      b.push_msg(proto::PoolQueryMsg{.session = 0, .targets = 0x3F});
    }
    b.endcaps[0].in_contact = ((contacts >> (2 * me)) & 1u) != 0;
    b.endcaps[1].in_contact = ((contacts >> (2 * me + 1)) & 1u) != 0;
    b.clock.advance_us(cycle_us);
    const Clock::time_point t0 = Clock::now();
    b.node.step();
    const Clock::time_point t1 = Clock::now();
    step_us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
  }
  std::sort(step_us.begin(), step_us.end());
  double sum = 0.0;
  for (double v : step_us) sum += v;
  const auto at = [&](double q) {
    return step_us[static_cast<std::size_t>(q * static_cast<double>(step_us.size() - 1))];
  };
  std::printf("steps %ld queries/cycle %ld mean %.2f us median %.2f us p99 %.2f us max %.2f us\n",
              steps, queries, sum / static_cast<double>(steps), at(0.5), at(0.99), step_us.back());
  return 0;
}
