// The open-loop sine driver: the wave formula, the gene mapping, and that the robot's rest
// lengths follow the commanded waves (no firmware, no sensors in the loop).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "sim_hal/virtual_robot.hpp"
#include "tools/train/sine_driver.hpp"
#include "tools/train/sine_team.hpp"

namespace sb::train {
namespace {

TEST(SineDriver, WaveFormula) {
  const SineMuscle m{.offset_m = 0.9, .amplitude_m = 0.1, .phase_rad = 0.5, .frequency_hz = 0.25};
  EXPECT_DOUBLE_EQ(sine_rest_length_m(m, 0.0), 0.9 + 0.1 * std::sin(0.5));
  EXPECT_NEAR(sine_rest_length_m(m, 1.0), 0.9 + 0.1 * std::sin(std::numbers::pi / 2 + 0.5), 1e-12);
  EXPECT_NEAR(sine_rest_length_m(m, 4.0), sine_rest_length_m(m, 0.0), 1e-12) << "period 1/f";
}

TEST(SineDriver, GenesMapToMusclesAndASharedFrequencyOverridesTheGene) {
  std::vector<std::vector<double>> genes;
  genes.reserve(24);
  for (int i = 0; i < 24; ++i) genes.push_back({0.7 + 0.01 * i, 0.02, 0.1 * i, 0.3});
  SineRanges ranges;
  SineController c = sine_from_team(genes, ranges);
  EXPECT_DOUBLE_EQ(c[5].offset_m, 0.75);
  EXPECT_DOUBLE_EQ(c[5].phase_rad, 0.5);
  EXPECT_DOUBLE_EQ(c[5].frequency_hz, 0.3);
  ranges.shared_frequency_hz = 0.8;
  c = sine_from_team(genes, ranges);
  EXPECT_DOUBLE_EQ(c[5].frequency_hz, 0.8);
  EXPECT_THROW(sine_from_team({{0.9, 0.0, 0.0, 0.3}}, ranges), std::invalid_argument);
}

TEST(SineDriver, RestLengthsFollowTheCommandedWaves) {
  sim::SimConfig config;
  SineController c{};
  for (int i = 0; i < 24; ++i) {
    // Slow enough for the 0.2 m/s motors (peak rate 2 pi f A = 0.025 m/s), so the rest length
    // must sit on the wave once the first slew from the initial length is over.
    c[static_cast<std::size_t>(i)] = {
        .offset_m = 0.88, .amplitude_m = 0.04, .phase_rad = 0.26 * i, .frequency_hz = 0.1};
  }
  double worst_m = 0.0;
  int checked = 0;
  run_sine(c, config, 1, 1.0, 6.0, [&](const sim::VirtualRobot& robot, double t_s) {
    if (t_s < 1.0) return;  // the initial slew
    for (int i = 0; i < 24; ++i) {
      const double want = sine_rest_length_m(c[static_cast<std::size_t>(i)], t_s);
      worst_m = std::max(worst_m, std::abs(robot.cable(i).rest_length_m - want));
    }
    ++checked;
  });
  EXPECT_GT(checked, 400);
  // One control period of lag at the peak rate: 0.025 m/s * 10 ms = 0.25 mm.
  EXPECT_LT(worst_m, 0.001);
}

TEST(SineDriver, NoWaveNoMotionAndTheSameSeedTheSameRun) {
  sim::SimConfig config;
  SineController still{};
  for (SineMuscle& m : still) m = {.offset_m = config.initial_rest_length_m(), .amplitude_m = 0.0};
  const SineRun r = run_sine(still, config, 3, 2.0, 5.0);
  EXPECT_LT(r.displacement_m, 0.02);
  EXPECT_EQ(r.flops, 0);

  SineController wave{};
  for (int i = 0; i < 24; ++i) {
    wave[static_cast<std::size_t>(i)] = {
        .offset_m = 0.85, .amplitude_m = 0.2, .phase_rad = 0.7 * i, .frequency_hz = 0.4};
  }
  const SineRun a = run_sine(wave, config, 3, 2.0, 8.0);
  const SineRun b = run_sine(wave, config, 3, 2.0, 8.0);
  EXPECT_EQ(a.displacement_m, b.displacement_m);
  EXPECT_EQ(a.max_tension_N, b.max_tension_N);
  EXPECT_GT(a.displacement_m, r.displacement_m) << "a strong wave moves the robot";
  EXPECT_DOUBLE_EQ(a.duration_s, 8.0);
}

}  // namespace
}  // namespace sb::train
