#include "sim_hal/hil/server_port.hpp"

#include "hal/linux/socketcan_port.hpp"
#include "sim_hal/bus/frame_bits.hpp"

namespace sb::sim::hil {

// A receive takes what one recvmmsg call can.
ServerPort::ServerPort(hal::CanPort& port)
    : port_(port),
      batch_(dynamic_cast<hal::CanBatchPort*>(&port)),
      rx_(hal::SocketCanPort::kBatchFrames) {}

std::size_t ServerPort::receive(std::span<hal::CanFrame> out) {
  if (batch_ != nullptr) return batch_->recv_batch(out).frames;
  std::size_t n = 0;
  while (n < out.size() && port_.poll(out[n]) == hal::CanStatus::kOk) ++n;
  return n;
}

SentFrames ServerPort::send(std::span<const hal::CanFrame> frames, std::uint32_t budget_us) {
  SentFrames sent;
  if (batch_ != nullptr) {
    sent.frames = batch_->send_batch(frames, budget_us).frames;
  } else {
    for (const hal::CanFrame& f : frames) {
      if (port_.send(f, 0) != hal::CanStatus::kOk) break;
      ++sent.frames;
    }
  }
  for (std::size_t i = 0; i < sent.frames; ++i) {
    sent.bits += static_cast<std::uint64_t>(can_frame_bits_on_wire(frames[i]));
  }
  return sent;
}

}  // namespace sb::sim::hil
