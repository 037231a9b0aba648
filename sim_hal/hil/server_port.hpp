#pragma once
// The HIL server's side of one CAN port (the robot bus, or a strut's drive bus): the port's batch
// calls where it has them (SocketCAN: one recvmmsg/sendmmsg for many frames, since the syscalls
// are what costs), one frame a call where it has not (the tests' fake ports). Which of the two is
// decided once, when the port is wrapped, not every cycle.
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "hal/can_port.hpp"

namespace sb::sim::hil {

// What a send put on the bus: the first `frames` of the batch; the rest did not go out.
struct SentFrames {
  std::size_t frames = 0;
  std::uint64_t bits = 0;  // of those frames on the wire, stuffing included
};

class ServerPort {
 public:
  explicit ServerPort(hal::CanPort& port);

  hal::CanPort& port() { return port_; }

  // Takes up to out.size() queued frames without blocking; returns how many.
  std::size_t receive(std::span<hal::CanFrame> out);
  // Sends frames in order: as one batch that may wait budget_us in all for room in the transmit
  // queue, or, without batch calls, one by one without waiting, up to the first one refused.
  SentFrames send(std::span<const hal::CanFrame> frames, std::uint32_t budget_us);

  // Hands every queued frame to on_frame, in at most max_batches receives: the bound on one
  // cycle's work, so a flood beyond it waits for the next cycle.
  template <class OnFrame>
  void drain(int max_batches, OnFrame&& on_frame) {
    for (int b = 0; b < max_batches; ++b) {
      const std::size_t n = receive(std::span(rx_));
      for (std::size_t i = 0; i < n; ++i) on_frame(rx_[i]);
      if (n < rx_.size()) return;
    }
  }

 private:
  hal::CanPort& port_;
  hal::CanBatchPort* batch_;  // port_ when it moves batches, else null
  std::vector<hal::CanFrame> rx_;
};

}  // namespace sb::sim::hil
