#pragma once
// The winch between a CiA 402 drive's units and the cable's: encoder counts <-> rest length,
// counts per second <-> cable speed, current per mille (0x6078) <-> tension.
//
// Positions are absolute: the drive's position 0 is a rest length of 0 m (a homed or absolute
// encoder, counts growing as cable pays out), so counts = rest_length_m * gear * counts_per_rev /
// (2 pi r). Tension is what the motor's current holds at the spool: I = pm / 1000 * rated,
// torque at the spool = I * kt * gear, tension = torque / r (positive current reels in, i.e.
// pulls against the cable's tension). Conversions into drive units round to nearest (half away
// from zero) and saturate at the integer type's bounds; NaN becomes 0.
#include <cstdint>
#include <limits>
#include <numbers>

#include "firmware/config.hpp"

namespace sb::fw::cia402 {

struct DriveUnits {
  double counts_per_m = 0.0;            // encoder counts per metre of cable
  double tension_N_per_permille = 0.0;  // tension one per mille of rated current holds
};

constexpr DriveUnits drive_units(const DriveConfig& c) {
  const double r = static_cast<double>(c.spool_radius_m);
  const double gear = static_cast<double>(c.gear_ratio);
  DriveUnits u;
  u.counts_per_m =
      gear * static_cast<double>(c.encoder_counts_per_motor_rev) / (2.0 * std::numbers::pi * r);
  u.tension_N_per_permille = static_cast<double>(c.motor_rated_current_A) / 1000.0 *
                             static_cast<double>(c.torque_constant_Nm_per_A) * gear / r;
  return u;
}

// Rounds to nearest, half away from zero, into [lo, hi] of T.
template <class T>
constexpr T saturate_round(double x) {
  constexpr double lo = static_cast<double>(std::numeric_limits<T>::min());
  constexpr double hi = static_cast<double>(std::numeric_limits<T>::max());
  if (!(x == x)) return T{0};
  if (x <= lo) return std::numeric_limits<T>::min();
  if (x >= hi) return std::numeric_limits<T>::max();
  const double r = x >= 0.0 ? x + 0.5 : x - 0.5;
  const auto whole = static_cast<std::int64_t>(r);  // truncates toward zero
  if (static_cast<double>(whole) >= hi) return std::numeric_limits<T>::max();
  if (static_cast<double>(whole) <= lo) return std::numeric_limits<T>::min();
  return static_cast<T>(whole);
}

constexpr std::int32_t rest_length_to_counts(double rest_length_m, const DriveUnits& u) {
  return saturate_round<std::int32_t>(rest_length_m * u.counts_per_m);
}
constexpr double counts_to_rest_length_m(std::int32_t counts, const DriveUnits& u) {
  return static_cast<double>(counts) / u.counts_per_m;
}

// A speed is a magnitude (0x6081 is unsigned): a negative one is 0.
constexpr std::uint32_t speed_to_counts_per_s(double speed_mps, const DriveUnits& u) {
  return saturate_round<std::uint32_t>(speed_mps * u.counts_per_m);
}
constexpr double counts_per_s_to_speed_mps(std::uint32_t counts_per_s, const DriveUnits& u) {
  return static_cast<double>(counts_per_s) / u.counts_per_m;
}

constexpr std::int16_t tension_to_current_permille(double tension_N, const DriveUnits& u) {
  return saturate_round<std::int16_t>(tension_N / u.tension_N_per_permille);
}
constexpr double current_permille_to_tension_N(std::int16_t permille, const DriveUnits& u) {
  return static_cast<double>(permille) * u.tension_N_per_permille;
}

// The rest-length band as software position limits (0x607D), rounded inward so the drive's band
// is never wider than the board's.
struct PositionLimits {
  std::int32_t min_counts = 0;
  std::int32_t max_counts = 0;
};
constexpr PositionLimits position_limits(const RestLengthLimits& limits, const DriveUnits& u) {
  const double lo = static_cast<double>(limits.min_m) * u.counts_per_m;
  const double hi = static_cast<double>(limits.max_m) * u.counts_per_m;
  PositionLimits p;
  p.min_counts = saturate_round<std::int32_t>(lo);
  if (static_cast<double>(p.min_counts) < lo &&
      p.min_counts < std::numeric_limits<std::int32_t>::max())
    ++p.min_counts;
  p.max_counts = saturate_round<std::int32_t>(hi);
  if (static_cast<double>(p.max_counts) > hi &&
      p.max_counts > std::numeric_limits<std::int32_t>::min())
    --p.max_counts;
  return p;
}

}  // namespace sb::fw::cia402
