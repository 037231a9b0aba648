// Stepping the virtual robot does not touch the heap once Bullet's pools have grown: malloc is
// interposed (this binary's definition wins over libc's for Bullet too) and counted.
#include <gtest/gtest.h>

#include <cstddef>

#include "firmware/topology/geometry.hpp"
#include "sim_hal/virtual_robot.hpp"

// glibc's own malloc, for the counting wrapper below.
extern "C" void* __libc_malloc(std::size_t size);  // NOLINT(bugprone-reserved-identifier)

namespace {
bool g_counting = false;
long g_mallocs = 0;
}  // namespace

#if !defined(__SANITIZE_ADDRESS__)
extern "C" void* malloc(std::size_t size) {
  if (g_counting) ++g_mallocs;
  return __libc_malloc(size);
}
#endif

namespace sb::sim {
namespace {

class SimNoAlloc : public ::testing::TestWithParam<TerrainKind> {};

TEST_P(SimNoAlloc, AfterWarmUp) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "AddressSanitizer owns malloc";
#endif
  SimConfig config;
  config.terrain.kind = GetParam();
  VirtualRobot robot(config, 1);
  auto drive = [&robot](int periods, int phase) {
    for (int k = 0; k < periods; ++k) {
      if (k % 100 == 0) {
        for (int c = 0; c < topo::kCables; ++c) {
          robot.command_rest_length(c, 0.6 + 0.05 * ((7 * (k / 100 + phase) + 13 * c) % 11));
        }
      }
      robot.step_control_period();
    }
  };
  drive(1000, 0);  // 10 s: contact pools and solver arrays reach their working size
  g_mallocs = 0;
  g_counting = true;
  drive(2000, 5);  // 20 s more, other commands
  g_counting = false;
  EXPECT_EQ(g_mallocs, 0);
}

INSTANTIATE_TEST_SUITE_P(Sim, SimNoAlloc,
                         ::testing::Values(TerrainKind::kFlat, TerrainKind::kHills),
                         [](const ::testing::TestParamInfo<TerrainKind>& p) {
                           return std::string(terrain_kind_name(p.param));
                         });

TEST(SimMallocCounter, SeesAllocations) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "AddressSanitizer owns malloc";
#endif
  g_mallocs = 0;
  g_counting = true;
  { const VirtualRobot robot(SimConfig{}, 1); }
  g_counting = false;
  EXPECT_GT(g_mallocs, 0);
}

}  // namespace
}  // namespace sb::sim
