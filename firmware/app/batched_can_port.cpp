#include "firmware/app/batched_can_port.hpp"

#include <algorithm>
#include <span>

namespace sb::fw::app {

void BatchedCanPort::begin_cycle() {
  rx_left_over_ += rx_size_;
  std::array<hal::CanFrame, kRecvChunk> chunk{};
  // Bounded: at most as many calls as the ring has room for chunks.
  for (std::size_t calls = 0; calls < kRxCapacity / kRecvChunk; ++calls) {
    const std::size_t room = std::min(kRecvChunk, kRxCapacity - rx_size_);
    if (room == 0) return;
    const hal::CanBatchResult r = port_.recv_batch(std::span(chunk.data(), room));
    for (std::size_t i = 0; i < r.frames; ++i) {
      rx_[(rx_head_ + rx_size_) % kRxCapacity] = chunk[i];
      ++rx_size_;
    }
    rx_frames_ += r.frames;
    if (r.status != hal::CanStatus::kOk) {
      if (r.status != hal::CanStatus::kWouldBlock) pending_status_ = r.status;
      return;
    }
    if (r.frames < room) return;
  }
}

hal::CanStatus BatchedCanPort::end_cycle(std::uint32_t timeout_us) {
  if (tx_size_ == 0) return hal::CanStatus::kOk;
  const hal::CanBatchResult r = port_.send_batch(std::span(tx_.data(), tx_size_), timeout_us);
  tx_frames_ += r.frames;
  tx_failures_ += tx_size_ - r.frames;
  const bool whole = r.frames == tx_size_;
  if (!whole) ++tx_failed_batches_;
  // A batch cut short with a status that claims success would be a port's bug; count it as one.
  last_batch_ = whole ? hal::CanStatus::kOk
                      : (r.status == hal::CanStatus::kOk ? hal::CanStatus::kError : r.status);
  tx_size_ = 0;
  return last_batch_;
}

hal::CanStatus BatchedCanPort::send(const hal::CanFrame& frame, std::uint32_t /*timeout_us*/) {
  if (tx_size_ == kTxCapacity) {
    ++tx_failures_;
    ++ring_full_drops_;
    return hal::CanStatus::kWouldBlock;
  }
  tx_[tx_size_++] = frame;
  return last_batch_;
}

hal::CanErrorCounters BatchedCanPort::error_counters() const {
  hal::CanErrorCounters c = port_.error_counters();
  c.tx_dropped += ring_full_drops_;
  return c;
}

hal::CanStatus BatchedCanPort::poll(hal::CanFrame& out) {
  if (rx_size_ == 0) {
    const hal::CanStatus s = pending_status_;
    pending_status_ = hal::CanStatus::kOk;
    return s == hal::CanStatus::kOk ? hal::CanStatus::kWouldBlock : s;
  }
  out = rx_[rx_head_];
  rx_head_ = (rx_head_ + 1) % kRxCapacity;
  --rx_size_;
  return hal::CanStatus::kOk;
}

}  // namespace sb::fw::app
