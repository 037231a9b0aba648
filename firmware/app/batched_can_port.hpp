#pragma once
// A CanPort over SocketCAN that moves frames in batches: one recvmmsg at the start of a cycle fills
// a receive ring that poll() then serves, and the frames a cycle sends go out in one sendmmsg at
// its end. A board then makes two or three system calls per cycle instead of one per frame — the
// difference between holding 100 Hz and not inside the one-CPU vcan sandbox. Also counts traffic
// for strut-fw's final statistics.
//
// Send failures reach the node twice: error_counters().tx_dropped rises by every frame a batch did
// not put on the bus (the port's count) and every frame the full ring refused (this class's),
// which note_bus_counters() turns into kFaultBusError; and after a batch that failed, send() says
// how (kDown, kBusOff, kWouldBlock, kError) until one goes out whole, so the board knows its
// status frame is unlikely to be heard. The frame is still queued: the interface may be back.
#include <array>
#include <cstdint>

#include "hal/can_port.hpp"

namespace sb::fw::app {

class BatchedCanPort final : public hal::CanPort {
 public:
  explicit BatchedCanPort(hal::CanBatchPort& port) : port_(port) {}

  // Takes what the kernel has queued, as far as the ring has room.
  void begin_cycle();
  // Sends what the cycle queued; frames the bus did not take count as failures. Returns how the
  // batch ended (kOk also when there was nothing to send).
  hal::CanStatus end_cycle(std::uint32_t timeout_us);

  hal::CanStatus send(const hal::CanFrame& frame, std::uint32_t timeout_us) override;
  hal::CanStatus poll(hal::CanFrame& out) override;
  bool set_filters(std::span<const hal::CanFilter> filters) override {
    return port_.set_filters(filters);
  }
  hal::CanErrorCounters error_counters() const override;

  std::uint64_t tx_frames() const { return tx_frames_; }
  // Frames never sent: refused by the full ring, or left over by a batch that failed.
  std::uint64_t tx_failures() const { return tx_failures_; }
  // Cycles whose batch did not go out whole.
  std::uint64_t tx_failed_batches() const { return tx_failed_batches_; }
  std::uint64_t rx_frames() const { return rx_frames_; }
  // Frames a cycle's step left in the ring for the next one (counted at each begin_cycle).
  std::uint64_t rx_left_over() const { return rx_left_over_; }

 private:
  static constexpr std::size_t kRxCapacity = hal::kRxQueueFrames;
  static constexpr std::size_t kTxCapacity = 16;
  static constexpr std::size_t kRecvChunk = 64;

  hal::CanBatchPort& port_;
  std::array<hal::CanFrame, kRxCapacity> rx_{};
  std::size_t rx_head_ = 0;
  std::size_t rx_size_ = 0;
  // A bus-off or interface-down report seen while batching, handed to the next poll().
  hal::CanStatus pending_status_ = hal::CanStatus::kOk;
  std::array<hal::CanFrame, kTxCapacity> tx_{};
  std::size_t tx_size_ = 0;
  // How the last batch ended; send() reports it while it is a failure.
  hal::CanStatus last_batch_ = hal::CanStatus::kOk;
  std::uint32_t ring_full_drops_ = 0;
  std::uint64_t tx_frames_ = 0;
  std::uint64_t tx_failures_ = 0;
  std::uint64_t tx_failed_batches_ = 0;
  std::uint64_t rx_frames_ = 0;
  std::uint64_t rx_left_over_ = 0;
};

}  // namespace sb::fw::app
