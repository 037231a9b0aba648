#pragma once
// The simulator's only source of randomness. std::mt19937_64 is bit-exactly specified by the
// standard, but the std distributions are not, so the conversions to doubles are done here: the
// same seed then gives the same numbers with any standard library.
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>

namespace sb::sim {

// SplitMix64 finaliser: derives independent stream seeds from one run seed.
constexpr std::uint64_t mix_seed(std::uint64_t seed, std::uint64_t stream) {
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ull * (stream + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

// Stream ids, so that adding a consumer of randomness never shifts another one's numbers.
enum class RngStream : std::uint64_t {
  kContactNoise = 1,
  kEpisodeCommands = 2,
  kHills = 3,
  kImu = 4,  // one engine per rod: mix_seed(seed, rod) as the seed
};

class Rng {
 public:
  Rng(std::uint64_t seed, RngStream stream)
      : engine_(mix_seed(seed, static_cast<std::uint64_t>(stream))) {}

  // Uniform in [0, 1) with 53 random bits.
  double uniform01() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform01(); }
  bool chance(double probability) { return uniform01() < probability; }
  // Standard normal, Box-Muller from the uniform doubles above, so it does not depend on the
  // standard library either. 1 - u keeps the logarithm finite.
  double normal() {
    const double u1 = 1.0 - uniform01();
    const double u2 = uniform01();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
  }

 private:
  std::mt19937_64 engine_;
};

}  // namespace sb::sim
