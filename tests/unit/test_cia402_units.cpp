// The winch conversions of the CiA 402 master (drive_units.hpp) both ways, at the 0.6-1.1 m
// bounds, and at the integer types' bounds, against the formulas written out here:
//   counts = rest_length_m * gear * counts_per_rev / (2 pi r)
//   tension_N = pm / 1000 * rated_A * kt * gear / r
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>

#include "firmware/drives/cia402/drive_units.hpp"

namespace sb::fw::cia402 {
namespace {

constexpr double kPi = 3.14159265358979323846;

// The defaults: r = 1 cm, 35:1, 4096 counts/rev, 0.0255 N m/A, 4 A rated.
double counts_per_m(const DriveConfig& c) {
  return static_cast<double>(c.gear_ratio) * static_cast<double>(c.encoder_counts_per_motor_rev) /
         (2.0 * kPi * static_cast<double>(c.spool_radius_m));
}

TEST(Cia402Units, DefaultsAreTheWinchOfDriveMechanics) {
  const DriveConfig c;
  const DriveUnits u = drive_units(c);
  // 35 * 4096 / (2 pi 0.01 m) = 2,281,634.0 counts per metre; the config's float radius
  // (0.00999999978 m) makes it 2,281,645.3, 5 ppm more (5 um at 1.1 m).
  EXPECT_NEAR(u.counts_per_m, 2'281'645.3, 0.1);
  // 1 per mille of 4 A = 4 mA; * 0.0255 N m/A * 35 / 0.01 m = 0.357 N.
  EXPECT_NEAR(u.tension_N_per_permille, 0.357, 1e-6);
}

TEST(Cia402Units, RestLengthToCountsAndBackAtTheBounds) {
  const DriveConfig c;
  const DriveUnits u = drive_units(c);
  for (const double m : {0.6, 0.85, 1.1}) {
    const std::int32_t counts = rest_length_to_counts(m, u);
    EXPECT_EQ(counts, static_cast<std::int32_t>(std::llround(m * counts_per_m(c)))) << m;
    // One count is 0.44 um of cable: back within half a count.
    EXPECT_NEAR(counts_to_rest_length_m(counts, u), m, 0.5 / counts_per_m(c)) << m;
  }
  EXPECT_EQ(rest_length_to_counts(0.6, u), 1'368'987);
  EXPECT_EQ(rest_length_to_counts(1.1, u), 2'509'810);
  EXPECT_EQ(rest_length_to_counts(0.0, u), 0);
  EXPECT_DOUBLE_EQ(counts_to_rest_length_m(0, u), 0.0);
}

TEST(Cia402Units, CountsRoundHalfAwayFromZeroAndSaturate) {
  DriveConfig c;
  DriveUnits u;
  u.counts_per_m = 1.0;  // a metre per count makes the rounding visible
  u.tension_N_per_permille = 1.0;
  EXPECT_EQ(rest_length_to_counts(2.5, u), 3);
  EXPECT_EQ(rest_length_to_counts(2.4999, u), 2);
  EXPECT_EQ(rest_length_to_counts(-2.5, u), -3);
  EXPECT_EQ(rest_length_to_counts(1e12, u), std::numeric_limits<std::int32_t>::max());
  EXPECT_EQ(rest_length_to_counts(-1e12, u), std::numeric_limits<std::int32_t>::min());
  EXPECT_EQ(rest_length_to_counts(2147483647.4, u), std::numeric_limits<std::int32_t>::max());
  EXPECT_EQ(rest_length_to_counts(std::nan(""), u), 0);
  EXPECT_DOUBLE_EQ(counts_to_rest_length_m(std::numeric_limits<std::int32_t>::max(), u),
                   2147483647.0);
  EXPECT_DOUBLE_EQ(counts_to_rest_length_m(std::numeric_limits<std::int32_t>::min(), u),
                   -2147483648.0);
  // The real winch saturates at 2^31 counts = 941 m of cable.
  const DriveUnits real = drive_units(c);
  EXPECT_EQ(rest_length_to_counts(942.0, real), std::numeric_limits<std::int32_t>::max());
  EXPECT_EQ(rest_length_to_counts(940.0, real), std::llround(940.0 * counts_per_m(c)));
}

TEST(Cia402Units, SpeedBothWaysAndUnsigned) {
  const DriveConfig c;
  const DriveUnits u = drive_units(c);
  // The training motor: 0.2 m/s = 456,329 counts/s (10,000 rpm at 0.3 m/s, drive_mechanics.hpp).
  EXPECT_EQ(speed_to_counts_per_s(0.2, u), 456'329u);
  EXPECT_NEAR(counts_per_s_to_speed_mps(456'329u, u), 0.2, 0.5 / counts_per_m(c));
  EXPECT_NEAR(speed_to_counts_per_s(0.3, u) / 4096.0 * 60.0 / 1.0, 10'027.0, 1.0) << "rpm";
  EXPECT_EQ(speed_to_counts_per_s(-0.1, u), 0u);
  EXPECT_EQ(speed_to_counts_per_s(1e9, u), std::numeric_limits<std::uint32_t>::max());
  EXPECT_EQ(speed_to_counts_per_s(0.0, u), 0u);
}

TEST(Cia402Units, CurrentPerMilleToTensionAndBack) {
  const DriveConfig c;
  const DriveUnits u = drive_units(c);
  const double n_per_pm = static_cast<double>(c.motor_rated_current_A) / 1000.0 *
                          static_cast<double>(c.torque_constant_Nm_per_A) *
                          static_cast<double>(c.gear_ratio) / static_cast<double>(c.spool_radius_m);
  for (const std::int16_t pm :
       {std::int16_t{0}, std::int16_t{140}, std::int16_t{841}, std::int16_t{-200},
        std::numeric_limits<std::int16_t>::max(), std::numeric_limits<std::int16_t>::min()}) {
    EXPECT_NEAR(current_permille_to_tension_N(pm, u), pm * n_per_pm, 1e-9) << pm;
    EXPECT_EQ(tension_to_current_permille(pm * n_per_pm, u), pm) << pm;
  }
  // The 300 N stall is 3.36 A = 840 per mille of 4 A.
  EXPECT_EQ(tension_to_current_permille(300.0, u), 840);
  EXPECT_NEAR(current_permille_to_tension_N(840, u), 300.0, 0.36);
  EXPECT_EQ(tension_to_current_permille(1e9, u), std::numeric_limits<std::int16_t>::max());
  EXPECT_EQ(tension_to_current_permille(-1e9, u), std::numeric_limits<std::int16_t>::min());
}

TEST(Cia402Units, PositionLimitsAreTheRestLengthBandRoundedInward) {
  const DriveConfig c;
  const DriveUnits u = drive_units(c);
  const RestLengthLimits band;  // 0.6 .. 1.1 m
  const PositionLimits p = position_limits(band, u);
  const double lo = static_cast<double>(band.min_m) * counts_per_m(c);
  const double hi = static_cast<double>(band.max_m) * counts_per_m(c);
  EXPECT_EQ(p.min_counts, static_cast<std::int32_t>(std::ceil(lo)));
  EXPECT_EQ(p.max_counts, static_cast<std::int32_t>(std::floor(hi)));
  EXPECT_GE(counts_to_rest_length_m(p.min_counts, u), static_cast<double>(band.min_m));
  EXPECT_LE(counts_to_rest_length_m(p.max_counts, u), static_cast<double>(band.max_m));
  EXPECT_EQ(p.min_counts, 1'368'988);
  EXPECT_EQ(p.max_counts, 2'509'809);
  // Exactly on a count: no rounding.
  DriveUnits one;
  one.counts_per_m = 10.0;
  const PositionLimits q = position_limits(RestLengthLimits{.min_m = 0.5f, .max_m = 1.0f}, one);
  EXPECT_EQ(q.min_counts, 5);
  EXPECT_EQ(q.max_counts, 10);
}

}  // namespace
}  // namespace sb::fw::cia402
