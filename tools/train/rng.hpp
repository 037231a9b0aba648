#pragma once
// Training's own randomness. std::mt19937_64 is bit-exactly specified by the standard but the std
// distributions and std::shuffle are not, so every conversion is written out here: the same seed
// gives the same populations with any standard library, and a checkpoint holds the whole state
// (the engine only: nothing is cached between draws).
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "sim_hal/util/rng.hpp"

namespace sb::train {

class TrainRng {
 public:
  explicit TrainRng(std::uint64_t seed) : engine_(seed) {}

  std::uint64_t next_u64() { return engine_(); }
  // Uniform in [0, 1) with 53 random bits.
  double uniform01() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform01(); }
  // Uniform in [0, n) without modulo bias (rejection of the incomplete top block).
  std::uint64_t below(std::uint64_t n) {
    const std::uint64_t limit = UINT64_MAX - UINT64_MAX % n;
    std::uint64_t x = engine_();
    while (x >= limit) x = engine_();
    return x % n;
  }
  // Standard normal by Box-Muller; the second value is dropped so that no state hides outside
  // the engine.
  double normal() {
    const double u1 = 1.0 - uniform01();  // (0, 1]: log stays finite
    const double u2 = uniform01();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
  }
  // Fisher-Yates.
  template <class T>
  void shuffle(std::vector<T>& v) {
    for (std::size_t i = v.size(); i > 1; --i) {
      const std::size_t j = static_cast<std::size_t>(below(i));
      std::swap(v[i - 1], v[j]);
    }
  }

  std::string state_text() const {
    std::ostringstream out;
    out << engine_;
    return out.str();
  }
  void set_state_text(const std::string& text) {
    std::istringstream in(text);
    in >> engine_;
    if (in.fail()) throw std::runtime_error("checkpoint: the RNG state does not parse");
  }

  bool operator==(const TrainRng& other) const { return engine_ == other.engine_; }

 private:
  std::mt19937_64 engine_;
};

// Per-episode seed from (run seed, generation, team): every episode is reproducible on its own,
// whatever thread or machine evaluates it.
constexpr std::uint64_t episode_seed(std::uint64_t run_seed, std::uint64_t generation,
                                     std::uint64_t team) {
  return sim::mix_seed(sim::mix_seed(run_seed, generation), team);
}

}  // namespace sb::train
