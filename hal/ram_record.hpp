#pragma once
// One record of at most N bytes held in RAM, with PolicyStore's read/write contract: the in-memory
// stores (the simulated boards', a bench board's without --store, the tests') keep their key and
// safety records in it.
#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

namespace sb::hal {

template <std::size_t N>
class RamRecord {
 public:
  std::size_t read(std::span<std::uint8_t> out) const {
    std::copy_n(bytes_.begin(), std::min(out.size(), size_), out.begin());
    return size_;
  }
  bool write(std::span<const std::uint8_t> in) {
    if (in.size() > N) return false;
    std::copy(in.begin(), in.end(), bytes_.begin());
    size_ = in.size();
    written_ = true;
    return true;
  }
  bool written() const { return written_; }

 private:
  std::array<std::uint8_t, N> bytes_{};
  std::size_t size_ = 0;
  bool written_ = false;
};

}  // namespace sb::hal
