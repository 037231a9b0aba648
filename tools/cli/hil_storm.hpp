#pragma once
// A garbage-frame generator for fault tests: random ids over the whole 11-bit space (the table's
// ids and the unused ones) but the e-stop's (0x000) and the reserved host control's (0x500),
// random lengths and payloads, at a bounded rate, from its own socket.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "hal/can_frame.hpp"
#include "sim_hal/util/rng.hpp"

namespace sb::hal {
class SocketCanPort;
}

namespace sb::cli {

class FrameStorm {
 public:
  // Throws std::runtime_error (one line) when the bus cannot be opened.
  FrameStorm(const std::string& iface, double frames_per_s, std::uint64_t seed);
  ~FrameStorm();
  FrameStorm(const FrameStorm&) = delete;
  FrameStorm& operator=(const FrameStorm&) = delete;

  // Sends the frames due by now_us (monotonic) since the first call, in one batch.
  void tick(std::uint64_t now_us);
  std::uint64_t sent() const { return sent_; }
  std::uint64_t refused() const { return refused_; }

 private:
  std::unique_ptr<hal::SocketCanPort> port_;
  double frames_per_s_;
  sim::Rng rng_;
  std::uint64_t start_us_ = 0;
  std::uint64_t due_ = 0;
  std::uint64_t sent_ = 0;
  std::uint64_t refused_ = 0;
  std::vector<hal::CanFrame> batch_;
};

}  // namespace sb::cli
