#include "hal/linux/getrandom_entropy.hpp"

#include <sys/random.h>

#include <cerrno>
#include <cstddef>

namespace sb::hal {

bool GetrandomEntropy::fill(std::span<std::uint8_t> out) {
  std::size_t got = 0;
  // A request of at most 256 bytes is not cut short by a signal once the pool is ready; the
  // bound only keeps a misbehaving kernel from looping us.
  for (int call = 0; call < 4 && got < out.size(); ++call) {
    const ssize_t n = getrandom(out.data() + got, out.size() - got, GRND_NONBLOCK);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    got += static_cast<std::size_t>(n);
  }
  return got == out.size();
}

}  // namespace sb::hal
